#pragma once
/// \file
/// Soft (maximum-entropy) value iteration in log space: V(s) = log sum_a exp Q(s, a), Q(s, a) =
/// R(s, a) + discount sum_s' T(s, a, s') V(s'), and the stochastic policy
/// pi(a | s) = exp(Q(s, a) - V(s)) of Ziebart's MaxEnt IRL, which the dissertation uses for
/// Pr(a | s) (section 6.3, reference [62]). Every normaliser factors out the largest term, so
/// rewards of magnitude 1e6 with discount 0.999 stay finite.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/detail/backup.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

struct SoftValueIterationOptions {
  /// Stop when max_s |V_k(s) - V_{k-1}(s)| <= tolerance * (1 + max_s |V_k(s)|).
  double tolerance = 1e-10;
  int max_iterations = 100000;
  bool warm_start = false;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (tolerance >= 0.0 && max_iterations >= 1) ? Status::kOk : Status::kInvalidOptions;
  }
};

/// Scratch for soft value iteration: the next values (S) and Q (S * A).
struct SoftValueIterationWorkspace {
  std::span<double> next_values{};
  std::span<double> q{};

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t states, std::int32_t actions) {
    return ArenaBytes<double>(static_cast<std::size_t>(states)) +
           ArenaBytes<double>(static_cast<std::size_t>(states) * static_cast<std::size_t>(actions));
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t states, std::int32_t actions) {
    next_values = arena.Allocate<double>(static_cast<std::size_t>(states));
    q = arena.Allocate<double>(static_cast<std::size_t>(states) * static_cast<std::size_t>(actions));
    return (next_values.empty() || q.empty()) ? Status::kCapacityExceeded : Status::kOk;
  }
};

struct SoftValueIterationSummary {
  int iterations = 0;
  double final_change = 0.0;
  Termination termination = Termination::kIterationLimit;
};

namespace detail {

/// One soft sweep: Q from v_in, then v_out(s) = logsumexp over applicable actions.
template <int kSlots>
inline void SoftSweep(const MdpView& mdp, const double* reward, const double* v_in, double* v_out,
                      double* q, double* max_change, double* max_abs) {
  const int slots = mdp.max_successors();
  const std::int32_t actions = mdp.num_actions();
  const std::int32_t* next = mdp.next.data();
  const double* prob = mdp.probability.data();
  const std::uint8_t* count = mdp.successor_count.data();
  const double discount = mdp.discount;
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double change = 0.0;
  double largest = 0.0;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    const std::size_t first = static_cast<std::size_t>(s) * static_cast<std::size_t>(actions);
    double best = kNegInf;
    for (std::size_t row = first; row < first + static_cast<std::size_t>(actions); ++row) {
      const std::size_t base = row * static_cast<std::size_t>(slots);
      const double value =
          count[row] != 0
              ? reward[row] + discount * ExpectedValue<kSlots>(next + base, prob + base, v_in, slots)
              : kNegInf;
      q[row] = value;
      best = value > best ? value : best;
    }
    double sum = 0.0;
    for (std::size_t row = first; row < first + static_cast<std::size_t>(actions); ++row) {
      if (count[row] != 0) sum += Exp(q[row] - best);
    }
    const double v = best + Log(sum);
    const double diff = Abs(v - v_in[s]);
    change = !(diff <= change) ? diff : change;  // a NaN difference wins, so it is caught
    const double magnitude = Abs(v);
    largest = magnitude > largest ? magnitude : largest;
    v_out[s] = v;
  }
  *max_change = change;
  *max_abs = largest;
}

}  // namespace detail

/// Solves the soft Bellman equation by Jacobi sweeps from V = 0 (or `values` when warm-starting)
/// and writes pi(a | s) row-major into `policy` (S * A; 0 for inapplicable actions) if it is not
/// empty. Requires discount < 1. Each sweep is O(S A K) plus S A exponentials.
/// Fails with kInvalidOptions, kInvalidArgument (sizes, discount >= 1), kCapacityExceeded
/// (workspace), or kNumericalFailure if a value stops being finite.
[[nodiscard]] inline Status SolveSoftValueIteration(const MdpView& mdp,
                                                    std::span<const double> reward,
                                                    const SoftValueIterationOptions& options,
                                                    SoftValueIterationWorkspace& workspace,
                                                    std::span<double> values,
                                                    std::span<double> policy,
                                                    SoftValueIterationSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const std::size_t rows = mdp.sizes.rows();
  if (reward.size() != rows || values.size() != states ||
      (!policy.empty() && policy.size() != rows) || !(mdp.discount < 1.0)) {
    return Status::kInvalidArgument;
  }
  if (workspace.next_values.size() < states || workspace.q.size() < rows) {
    return Status::kCapacityExceeded;
  }
  SoftValueIterationSummary local;
  SoftValueIterationSummary& sum = summary != nullptr ? *summary : local;
  sum = SoftValueIterationSummary{};
  if (!options.warm_start) {
    for (double& v : values) v = 0.0;
  }
  double* current = values.data();
  double* scratch = workspace.next_values.data();
  bool finite = true;
  detail::DispatchSlots(mdp.max_successors(), [&](auto k_const) {
    constexpr int kSlots = decltype(k_const)::value;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (options.deadline.Expired()) {
        sum.termination = Termination::kDeadline;
        break;
      }
      double change = 0.0;
      double largest = 0.0;
      detail::SoftSweep<kSlots>(mdp, reward.data(), current, scratch, workspace.q.data(), &change,
                                &largest);
      double* t = current;
      current = scratch;
      scratch = t;
      sum.iterations = it + 1;
      sum.final_change = change;
      if (!IsFinite(change) || !IsFinite(largest)) {
        finite = false;
        break;
      }
      if (change <= options.tolerance * (1.0 + largest)) {
        sum.termination = Termination::kConverged;
        break;
      }
    }
  });
  if (current != values.data()) {
    for (std::size_t s = 0; s < states; ++s) values[s] = current[s];
  }
  if (!finite) return Status::kNumericalFailure;
  for (const double v : values) {
    if (!IsFinite(v)) return Status::kNumericalFailure;
  }
  if (!policy.empty()) {
    // Q from the final values, so that the policy matches them exactly.
    detail::ComputeQ(mdp, reward.data(), values.data(), mdp.discount, workspace.q.data());
    for (std::size_t s = 0; s < states; ++s) {
      double best = -std::numeric_limits<double>::infinity();
      const std::size_t first = s * static_cast<std::size_t>(mdp.num_actions());
      for (std::size_t row = first; row < first + static_cast<std::size_t>(mdp.num_actions()); ++row) {
        if (mdp.successor_count[row] != 0 && workspace.q[row] > best) best = workspace.q[row];
      }
      double total = 0.0;
      for (std::size_t row = first; row < first + static_cast<std::size_t>(mdp.num_actions()); ++row) {
        policy[row] = mdp.successor_count[row] != 0 ? Exp(workspace.q[row] - best) : 0.0;
        total += policy[row];
      }
      for (std::size_t row = first; row < first + static_cast<std::size_t>(mdp.num_actions()); ++row) {
        policy[row] /= total;
      }
    }
  }
  return Status::kOk;
}

/// Finite-horizon soft value iteration, the backward pass of maximum causal entropy IRL
/// (Ziebart's soft-max value iteration, reference [62] of the dissertation): with V_horizon = 0,
///   Q_t(s, a) = R(s, a) + discount sum_s' T(s, a, s') V_{t+1}(s'),   V_t(s) = log sum_a exp Q_t(s, a),
/// and the time-indexed policy pi_t(a | s) = exp(Q_t(s, a) - V_t(s)), written row-major to
/// policy[(t * S + s) * A + a] for t = 0 .. horizon-1. `values` receives V_0. The gradient of
/// sum_s mu0(s) V_0(s) with respect to reward weights is the expected (discounted) feature count
/// of that policy from mu0, which makes V_0 the log-partition function of the MaxEnt dual.
/// If `entry` (horizon * S) is not empty, *entry_value receives sum_t sum_s entry[t * S + s]
/// V_t(s), the log-partition function of episodes that start at several slices
/// (DemonstrationStatistics::entry). The discount may be 1. O(horizon S A K) plus horizon S A
/// exponentials. Fails with kInvalidArgument (sizes, horizon < 1), kCapacityExceeded (workspace)
/// or kNumericalFailure.
[[nodiscard]] inline Status SolveFiniteHorizonSoftValueIteration(const MdpView& mdp,
                                                                 std::span<const double> reward,
                                                                 int horizon, double discount,
                                                                 SoftValueIterationWorkspace& workspace,
                                                                 std::span<double> values,
                                                                 std::span<double> policy,
                                                                 std::span<const double> entry = {},
                                                                 double* entry_value = nullptr) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const std::size_t rows = mdp.sizes.rows();
  if (horizon < 1 || reward.size() != rows || values.size() != states ||
      policy.size() != rows * static_cast<std::size_t>(horizon) || !(discount >= 0.0 && discount <= 1.0) ||
      (!entry.empty() && (entry.size() != states * static_cast<std::size_t>(horizon) || entry_value == nullptr))) {
    return Status::kInvalidArgument;
  }
  double entered = 0.0;
  if (workspace.next_values.size() < states || workspace.q.size() < rows) return Status::kCapacityExceeded;
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double* v = values.data();
  for (std::size_t s = 0; s < states; ++s) v[s] = 0.0;
  double* q = workspace.q.data();
  for (int t = horizon - 1; t >= 0; --t) {
    detail::ComputeQ(mdp, reward.data(), v, discount, q);
    double* pi = policy.data() + static_cast<std::size_t>(t) * rows;
    for (std::size_t s = 0; s < states; ++s) {
      const std::size_t first = s * actions;
      double best = kNegInf;
      for (std::size_t row = first; row < first + actions; ++row) {
        if (mdp.successor_count[row] != 0 && q[row] > best) best = q[row];
      }
      double total = 0.0;
      for (std::size_t row = first; row < first + actions; ++row) {
        pi[row] = mdp.successor_count[row] == 0 ? 0.0 : (q[row] == best ? 1.0 : Exp(q[row] - best));
        total += pi[row];
      }
      const double inverse = 1.0 / total;
      for (std::size_t row = first; row < first + actions; ++row) pi[row] *= inverse;
      workspace.next_values[s] = best + Log(total);
    }
    const double* entering = entry.empty() ? nullptr : entry.data() + static_cast<std::size_t>(t) * states;
    for (std::size_t s = 0; s < states; ++s) {
      v[s] = workspace.next_values[s];
      if (!IsFinite(v[s])) return Status::kNumericalFailure;
      if (entering != nullptr && entering[s] != 0.0) entered += entering[s] * v[s];
    }
  }
  if (entry_value != nullptr) *entry_value = entered;
  return Status::kOk;
}

}  // namespace irl
