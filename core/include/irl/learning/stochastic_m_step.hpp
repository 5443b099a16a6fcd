#pragma once
/// \file
/// Stochastic-gradient M-steps of Hidden Data EM (section 6.3.2). The gradient of the MaxEnt
/// dual decomposes over time steps (Eq. 6.15),
///   grad_t = sum_s sum_a (mu_t(s) pi_t(a | s) - Pr~(s, a; t)) phi(s, a),
/// where Pr~(s, a; t) is the E-step's state-action distribution at step t, and the weights take
/// one step theta -= rate * grad_t per time step, cycling through t = 0 .. horizon-1. The policy
/// pi is recomputed every `policy_refresh` updates, as in the dissertation's 10,000 iterations
/// with updates after blocks of 10 (see the option for the schedule of a time-indexed policy).
/// The variants differ in the state distribution mu_t:
/// - kSgd: the learner's own visitation, mu_0 = sum_a Pr~(s, a; 0) pushed forward through pi
///   (Eq. 6.15);
/// - kSgdApprox: one step of projection from the E-step's previous state distribution,
///   mu_t(s) = sum_{s', a'} T(s', a', s) pi_{t-1}(a' | s') sum_a'' Pr~(s', a''; t-1) (Eq. 6.16);
/// With trajectories of unequal length, t is the policy slice (demonstrations.hpp): the E-step
/// writes Pr~ by slice, and the first states of the trajectories that start at slice t (`entry`)
/// join mu_t in kSgd and kSgdApprox, as they join the exact gradient.
/// - kSgdEmpirical: the E-step's own state distribution, mu_t(s) = sum_a Pr~(s, a; t), which
///   needs no visitation at all but cannot learn state-only features.
/// The undiscounted program is used (the discount of MaxEntOptions is ignored here).
///
/// Two choices are left open by the text and are options here. The policy (`SgdPolicy`): by
/// default pi_t is time-indexed, from finite-horizon soft value iteration over the horizon; the
/// dissertation's Pr(a | s) carries no time index ("calculated using soft-max value iteration"),
/// which `kStationary` follows with discounted soft value iteration (the MDP's discount, warm-
/// started at every refresh). How kSgd computes mu_t (`SgdVisitation`): by default it carries the
/// previous update's mu_{t-1} one step forward (O(S A K) per update, like SGD-Approx); the
/// dissertation computes it recursively from mu_0 (section 7.2.3: "the need to recursively
/// calculate the state distribution for t timesteps"), which `kRecursive` follows at O(t S A K)
/// per update. The two give the same mu_t whenever the policy has not been refreshed in between,
/// and so always when refreshes fall at t = 0, as the default schedule of a time-indexed policy
/// (every `horizon` updates) makes them for horizons of 10 or more.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/learning/optimizers.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/solvers/soft_value_iteration.hpp"
#include "irl/solvers/visitation.hpp"

namespace irl {

enum class StochasticMStep : std::uint8_t { kSgd, kSgdApprox, kSgdEmpirical };

/// The policy in the gradient of Eq. 6.15 (see the file comment).
enum class SgdPolicy : std::uint8_t {
  kTimeIndexed,  ///< pi_t from finite-horizon soft value iteration (undiscounted)
  kStationary,   ///< one pi from discounted soft value iteration, the same at every t
};

/// How kSgd obtains the learner's state distribution mu_t (see the file comment).
enum class SgdVisitation : std::uint8_t {
  kCarried,    ///< the previous update's mu pushed one step forward
  kRecursive,  ///< mu_0 pushed forward t steps at every update, as the dissertation computes it
};

struct StochasticMStepOptions {
  StochasticMStep variant = StochasticMStep::kSgdEmpirical;
  double learning_rate = 0.05;
  int iterations = 10000;       ///< per-step updates
  /// Updates between recomputations of pi. 0 (the default) chooses by the policy's cost: 10 for
  /// kStationary, as the dissertation, and max(10, horizon) for kTimeIndexed, whose every
  /// recomputation costs `horizon` sweeps, so that its cost per update stays constant in the
  /// length (about one sweep per update) and SGD-Approx and SGD-Empirical keep the constant
  /// cost per update that section 7.2.3 gives them. With trajectories of at most 10 steps the
  /// two schedules are the same.
  int policy_refresh = 0;
  double max_magnitude = 1e4;   ///< weights are clamped to [-max, max]
  /// L2 term per step: l2 * theta joins every per-step gradient, the gradient of
  /// (l2 / 2) |theta|^2 on the per-step dual. Hidden Data EM sets it to L2PerStep of its
  /// MaxEntOptions::l2 (a prior's precision) and its E-step's statistics.
  double l2 = 0.0;
  SgdPolicy policy = SgdPolicy::kTimeIndexed;
  SgdVisitation visitation = SgdVisitation::kCarried;  ///< kSgd only
  /// kStationary: soft value iteration's relative stopping tolerance at each refresh (warm-
  /// started, so after the first refresh a few sweeps usually suffice).
  double stationary_tolerance = 1e-8;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (learning_rate > 0.0 && iterations >= 1 && policy_refresh >= 0 && max_magnitude > 0.0 &&
            stationary_tolerance > 0.0 && l2 >= 0.0 && IsFinite(l2))
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct StochasticMStepWorkspace {
  std::span<double> mu{};        ///< S
  std::span<double> mu_next{};   ///< S
  std::span<double> gradient{};  ///< F

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z) {
    return 2 * ArenaBytes<double>(static_cast<std::size_t>(z.states)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.features > 0 ? z.features : 1));
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z) {
    mu = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    mu_next = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    gradient = arena.Allocate<double>(static_cast<std::size_t>(z.features));
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

inline Status RefreshPolicy(const MdpView& mdp, std::span<const double> weights, int horizon, MaxEntWorkspace& w) {
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, w.reward));
  return SolveFiniteHorizonSoftValueIteration(mdp, w.reward, horizon, 1.0, w.soft, w.values,
                                              w.policy.first(mdp.sizes.rows() * static_cast<std::size_t>(horizon)));
}

/// The policy of the options' kind for `weights`. kStationary writes slice 0 of w.policy only
/// (and warm-starts from w.values unless `first`); CopyStationaryPolicy fills the other slices.
/// Adds the soft Bellman sweeps it made to *sweeps.
inline Status RefreshSgdPolicy(const MdpView& mdp, std::span<const double> weights, int horizon,
                               const StochasticMStepOptions& options, bool first, MaxEntWorkspace& w,
                               std::int64_t* sweeps) {
  if (options.policy == SgdPolicy::kTimeIndexed) {
    *sweeps += horizon;
    return RefreshPolicy(mdp, weights, horizon, w);
  }
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, w.reward));
  SoftValueIterationOptions soft;
  soft.tolerance = options.stationary_tolerance;
  soft.warm_start = !first;
  soft.deadline = options.deadline;
  SoftValueIterationSummary summary;
  const Status status =
      SolveSoftValueIteration(mdp, w.reward, soft, w.soft, w.values, w.policy.first(mdp.sizes.rows()), &summary);
  *sweeps += summary.iterations;
  return status;
}

/// Repeats slice 0 of the policy over the horizon, so that the workspace holds a time-indexed
/// policy as the rest of the learners expect.
inline void CopyStationaryPolicy(std::size_t rows, int horizon, MaxEntWorkspace& w) {
  for (std::size_t t = 1; t < static_cast<std::size_t>(horizon); ++t) {
    for (std::size_t r = 0; r < rows; ++r) w.policy[t * rows + r] = w.policy[r];
  }
}

}  // namespace detail

/// Runs the stochastic M-step from the weights passed in, against `step_marginals`
/// (horizon * S * A, from an E-step) and `entry` (horizon * S, DemonstrationStatistics::entry of
/// the same E-step). On return `weights` holds the final weights and the
/// MaxEnt workspace their time-indexed policy. O(iterations S A (F + K)) plus, per refresh (every
/// r updates, r as `policy_refresh` chooses), O(horizon S A K) for a time-indexed policy or
/// soft value iteration's sweeps for a stationary one.
[[nodiscard]] inline Status SolveStochasticMStep(const MdpView& mdp, std::span<const double> step_marginals,
                                                 std::span<const double> entry, int horizon,
                                                 const StochasticMStepOptions& options,
                                                 MaxEntWorkspace& maxent, StochasticMStepWorkspace& w,
                                                 std::span<double> weights, OptimizerSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const auto features = static_cast<std::size_t>(mdp.num_features());
  const std::size_t rows = mdp.sizes.rows();
  const auto h = static_cast<std::size_t>(horizon);
  if (horizon < 1 || weights.size() != features || step_marginals.size() < rows * h || entry.size() < states * h) {
    return Status::kInvalidArgument;
  }
  if (horizon > maxent.max_horizon || w.mu.size() < states || w.mu_next.size() < states ||
      w.gradient.size() < features) {
    return Status::kCapacityExceeded;
  }
  OptimizerSummary local;
  OptimizerSummary& sum = summary != nullptr ? *summary : local;
  sum = OptimizerSummary{};
  sum.termination = Termination::kIterationLimit;
  auto empirical_state = [&](std::size_t t, std::size_t s) {
    double p = 0.0;
    for (std::size_t a = 0; a < actions; ++a) p += step_marginals[t * rows + s * actions + a];
    return p;
  };
  const bool stationary = options.policy == SgdPolicy::kStationary;
  if (stationary && !(mdp.discount < 1.0)) return Status::kInvalidArgument;
  const int refresh = options.policy_refresh > 0 ? options.policy_refresh
                      : stationary               ? 10
                                                 : (horizon > 10 ? horizon : 10);
  // The slice of the policy in use at step t.
  auto policy_at = [&](std::size_t t) {
    return std::span<const double>(maxent.policy).subspan((stationary ? 0 : t) * rows, rows);
  };
  IRL_RETURN_IF_ERROR(detail::RefreshSgdPolicy(mdp, weights, horizon, options, true, maxent, &sum.policy_sweeps));
  // mu_t and scratch; a push-forward writes the scratch and the two trade places.
  double* mu = w.mu.data();
  double* next = w.mu_next.data();
  for (int it = 0; it < options.iterations; ++it) {
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    const std::size_t t = static_cast<std::size_t>(it) % h;
    if (it > 0 && it % refresh == 0) {
      IRL_RETURN_IF_ERROR(detail::RefreshSgdPolicy(mdp, weights, horizon, options, false, maxent, &sum.policy_sweeps));
    }
    const std::span<const double> pi = policy_at(t);
    // mu_t for this variant.
    // Adds the trajectories that start at slice k to a pushed distribution.
    auto enter = [&](std::size_t k, double* into) {
      for (std::size_t s = 0; s < states; ++s) into[s] += entry[k * states + s];
    };
    if (options.variant == StochasticMStep::kSgdEmpirical || t == 0) {
      for (std::size_t s = 0; s < states; ++s) mu[s] = empirical_state(t, s);
    } else if (options.variant == StochasticMStep::kSgdApprox) {
      for (std::size_t s = 0; s < states; ++s) next[s] = empirical_state(t - 1, s);
      detail::PushForward(mdp, policy_at(t - 1), next, mu);
      enter(t, mu);
      ++sum.visitation_steps;
    } else {
      // kSgd, the learner's own distribution: the previous update's mu_{t-1} pushed one step
      // (kCarried), or, as the dissertation computes it, mu_0 pushed t steps through the
      // current policy at every update (kRecursive).
      std::size_t k = t;
      if (options.visitation == SgdVisitation::kRecursive) {
        for (std::size_t s = 0; s < states; ++s) mu[s] = empirical_state(0, s);
        k = 1;
      }
      for (; k <= t; ++k) {
        detail::PushForward(mdp, policy_at(k - 1), mu, next);
        enter(k, next);
        double* pushed = next;
        next = mu;
        mu = pushed;
        ++sum.visitation_steps;
      }
    }
    for (std::size_t f = 0; f < features; ++f) w.gradient[f] = options.l2 * weights[f];
    for (std::size_t s = 0, row = 0; s < states; ++s) {
      for (std::size_t a = 0; a < actions; ++a, ++row) {
        const double d = mu[s] * pi[row] - step_marginals[t * rows + row];
        if (d == 0.0) continue;
        for (std::size_t f = 0; f < features; ++f) w.gradient[f] += d * mdp.features[row * features + f];
      }
    }
    double norm = 0.0;
    for (std::size_t f = 0; f < features; ++f) {
      double x = weights[f] - options.learning_rate * w.gradient[f];
      x = x > options.max_magnitude ? options.max_magnitude : (x < -options.max_magnitude ? -options.max_magnitude : x);
      weights[f] = x;
      norm = Abs(w.gradient[f]) > norm ? Abs(w.gradient[f]) : norm;
    }
    if (!IsFinite(norm)) return Status::kNumericalFailure;
    sum.gradient_norm = norm;
    sum.iterations = it + 1;
  }
  sum.evaluations = sum.iterations;
  // The final weights' policy, without a deadline: it must be complete, whatever time is left.
  StochasticMStepOptions final_options = options;
  final_options.deadline = Deadline{};
  IRL_RETURN_IF_ERROR(
      detail::RefreshSgdPolicy(mdp, weights, horizon, final_options, false, maxent, &sum.policy_sweeps));
  if (stationary) detail::CopyStationaryPolicy(rows, horizon, maxent);
  return Status::kOk;
}

}  // namespace irl
