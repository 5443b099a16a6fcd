#pragma once
/// \file
/// Maximum-entropy IRL (section 2.5; Ziebart et al.) in its causal, finite-horizon form: the
/// expert's trajectory distribution is the one of the time-indexed soft-max policy of
/// SolveFiniteHorizonSoftValueIteration, each demonstration an episode of its own length
/// (demonstrations.hpp), and the weights minimise the convex dual
///   L(theta) = sum_k sum_s entry_k(s) V_k(s; theta) - theta . phi-hat,
/// V_k the soft value with H - k steps to go and entry_k the first states of the trajectories
/// of length H - k. Its gradient is the expected minus the empirical feature counts,
///   dL/dtheta = sum_k sum_s nu_k(s) sum_a pi_k(a | s) phi(s, a) - phi-hat   (Eq. 6.14),
/// nu_k the state distribution at slice k of the episodes that entered at or before it
/// (ExpectedFeatureCountsFromEntries): the value and the gradient are one function for any mix
/// of lengths and terminal states. At the optimum the dual equals the entropy of the trajectory
/// distribution, which Hidden Data EM uses to choose among restarts.
///
/// The stationary form (MaxEntOptions::policy = kStationary): the discounted, infinite-horizon
/// maximum causal entropy program. One soft-max policy from soft value iteration to convergence
/// with the MDP's discount gamma (< 1), and the dual
///   L(theta) = sum_s start(s) V(s; theta) - theta . phi-hat_gamma,
/// phi-hat_gamma the demonstrations' counts with step t weighted by gamma^t, whose gradient is
/// the expected discounted counts from the first states (discounted visitation, Eq. 2.8) minus
/// phi-hat_gamma. It needs S A of policy memory instead of H S A. A demonstration is taken as a
/// whole episode, run until a terminal state ends it: one cut short is matched as if its episode
/// had ended with it (its unseen rest counts nothing in the data but does in the model), so logs
/// cut short are better learned with the time-indexed form.
///
/// Regularisation: SolveMaxEnt minimises the negative log posterior under a Gaussian prior of
/// precision l2 on the weights, per demonstrated step,
///   J(theta) = (N L(theta) + (l2 / 2) |theta|^2) / (N W) = L(theta) / W + l2 |theta|^2 / (2 N W),
/// N the trajectories and W the total step weight of one (the mean length when undiscounted), so
/// that the prior's pull fades as demonstrations accumulate. It keeps the program bounded below
/// when the counts to match lie on the boundary of what a soft-max policy can reach
/// (demonstrations from a deterministic expert), where the unregularised dual has no minimum and
/// the weights grow without limit.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/optimizers.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/solvers/soft_value_iteration.hpp"
#include "irl/solvers/visitation.hpp"

namespace irl {

/// The optimiser of SolveMaxEnt.
enum class MaxEntOptimizer : std::uint8_t {
  kAdaptiveExponentiatedGradient,  ///< Eq. 2.23, the dissertation's (MaxEntOptions::optimizer)
  kLbfgs,                          ///< limited-memory BFGS (MaxEntOptions::lbfgs)
};

/// The form of the learner's model (see the file comment).
enum class MaxEntPolicy : std::uint8_t {
  kTimeIndexed,  ///< finite horizon, a soft-max policy per number of steps to go (H S A)
  kStationary,   ///< discounted, infinite horizon, one soft-max policy (S A), the MDP's discount
};

/// Largest L-BFGS memory a MaxEntWorkspace holds.
inline constexpr int kMaxEntLbfgsMemory = 8;

struct MaxEntOptions {
  AegOptions optimizer{};
  /// L-BFGS by default: on the learners' problems it reaches the optimum in a tenth or fewer of
  /// the dual evaluations that AEG needs (the dissertation's optimiser, still one option away).
  MaxEntOptimizer method = MaxEntOptimizer::kLbfgs;
  /// Used when method is kLbfgs; memory at most kMaxEntLbfgsMemory.
  LbfgsOptions lbfgs{};
  /// Discount inside the time-indexed model; 1 is the undiscounted MaxEnt program. The
  /// stationary form uses the MDP's discount instead. Must equal the discount passed to
  /// ComputeDemonstrationStatistics (ModelDiscount says which).
  double discount = 1.0;
  MaxEntPolicy policy = MaxEntPolicy::kTimeIndexed;
  /// The stationary form's soft value iteration (its deadline is ignored: each solve runs to
  /// the tolerance).
  SoftValueIterationOptions stationary{};
  /// Precision of the Gaussian prior on the weights (1 / variance; see the file comment); 0 is
  /// the plain program. The default, 3, is the smallest of the l2 sweep's grid at which Hidden
  /// Data EM learns best from both optimal and soft experts (docs/gallery/README.md).
  double l2 = 3.0;

  [[nodiscard]] Status Validate() const {
    if (!(discount >= 0.0 && discount <= 1.0) || !(l2 >= 0.0 && IsFinite(l2))) return Status::kInvalidOptions;
    IRL_RETURN_IF_ERROR(stationary.Validate());
    if (method == MaxEntOptimizer::kLbfgs) {
      return lbfgs.memory <= kMaxEntLbfgsMemory ? lbfgs.Validate() : Status::kInvalidOptions;
    }
    return optimizer.Validate();
  }
};

/// Everything the dual needs: reward, time-indexed policy, values, and the sub-workspaces.
struct MaxEntWorkspace {
  std::span<double> reward{};    ///< S * A
  std::span<double> policy{};    ///< max_horizon * S * A
  std::span<double> values{};    ///< S
  std::span<double> expected{};  ///< F
  SoftValueIterationWorkspace soft{};
  VisitationWorkspace visitation{};
  AegWorkspace aeg{};
  LbfgsWorkspace lbfgs{};
  int max_horizon = 0;

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, int max_horizon) {
    const std::size_t rows = z.rows();
    return ArenaBytes<double>(rows) + ArenaBytes<double>(rows * static_cast<std::size_t>(max_horizon)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.states)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.features > 0 ? z.features : 1)) +
           SoftValueIterationWorkspace::Bytes(z.states, z.actions) + VisitationWorkspace::Bytes(z.states) +
           AegWorkspace::Bytes(z.features) + LbfgsWorkspace::Bytes(z.features, kMaxEntLbfgsMemory);
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, int horizon_capacity) {
    const std::size_t rows = z.rows();
    reward = arena.Allocate<double>(rows);
    policy = arena.Allocate<double>(rows * static_cast<std::size_t>(horizon_capacity));
    values = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    expected = arena.Allocate<double>(static_cast<std::size_t>(z.features));
    IRL_RETURN_IF_ERROR(soft.Create(arena, z.states, z.actions));
    IRL_RETURN_IF_ERROR(visitation.Create(arena, z.states));
    IRL_RETURN_IF_ERROR(aeg.Create(arena, z.features));
    IRL_RETURN_IF_ERROR(lbfgs.Create(arena, z.features, kMaxEntLbfgsMemory));
    max_horizon = horizon_capacity;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
  /// The policy of the last evaluation: pi_t(a | s) at [(t * S + s) * A + a].
  [[nodiscard]] std::span<const double> Policy(const MdpView& mdp, int horizon) const {
    return std::span<const double>(policy).first(mdp.sizes.rows() * static_cast<std::size_t>(horizon));
  }
};

/// L(theta) and dL/dtheta for `weights` (F). `gradient` may be empty. Leaves the time-indexed
/// policy of `weights` in the workspace. O(horizon S A (K + F)).
[[nodiscard]] inline Status EvaluateMaxEntDual(const MdpView& mdp, const DemonstrationStatistics& stats,
                                               double discount, std::span<const double> weights,
                                               MaxEntWorkspace& w, double* dual,
                                               std::span<double> gradient) {
  const auto features = static_cast<std::size_t>(mdp.num_features());
  if (weights.size() != features || (!gradient.empty() && gradient.size() != features) ||
      stats.horizon < 1) {
    return Status::kInvalidArgument;
  }
  if (stats.horizon > w.max_horizon ||
      stats.entry.size() < static_cast<std::size_t>(stats.horizon) * stats.start.size()) {
    return Status::kCapacityExceeded;  // a horizon beyond the workspace, or start-only statistics
  }
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, w.reward));
  const std::span<double> policy =
      w.policy.first(mdp.sizes.rows() * static_cast<std::size_t>(stats.horizon));
  double value = 0.0;
  IRL_RETURN_IF_ERROR(SolveFiniteHorizonSoftValueIteration(mdp, w.reward, stats.horizon, discount, w.soft,
                                                           w.values, policy, stats.entries(), &value));
  for (std::size_t f = 0; f < features; ++f) value -= weights[f] * stats.feature_counts[f];
  *dual = value;
  if (gradient.empty()) return Status::kOk;
  IRL_RETURN_IF_ERROR(ExpectedFeatureCountsFromEntries(mdp, policy, stats.horizon, stats.entries(), discount,
                                                       w.visitation, w.expected));
  for (std::size_t f = 0; f < features; ++f) gradient[f] = w.expected[f] - stats.feature_counts[f];
  return Status::kOk;
}

/// The discount of the learner's model for `options` on `mdp`: the MDP's for the stationary
/// form, options.discount for the time-indexed one. Demonstration statistics and E-steps weigh
/// step t by it. O(1).
[[nodiscard]] inline double ModelDiscount(const MaxEntOptions& options, const MdpView& mdp) {
  return options.policy == MaxEntPolicy::kStationary ? mdp.discount : options.discount;
}

/// The stationary form's L(theta) and dL/dtheta (see the file comment), `gradient` possibly
/// empty; `stats` must be computed with the MDP's discount. Leaves the stationary policy in the
/// first S * A entries of w.policy and V in w.values. Requires discount < 1. O(sweeps S A K)
/// for soft value iteration and as much for the visitation.
[[nodiscard]] inline Status EvaluateStationaryMaxEntDual(const MdpView& mdp, const DemonstrationStatistics& stats,
                                                         const SoftValueIterationOptions& soft,
                                                         std::span<const double> weights, MaxEntWorkspace& w,
                                                         double* dual, std::span<double> gradient) {
  const auto features = static_cast<std::size_t>(mdp.num_features());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (weights.size() != features || (!gradient.empty() && gradient.size() != features) || !(mdp.discount < 1.0) ||
      stats.start.size() != states) {
    return Status::kInvalidArgument;
  }
  if (w.policy.size() < mdp.sizes.rows()) return Status::kCapacityExceeded;
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, w.reward));
  const std::span<double> policy = w.policy.first(mdp.sizes.rows());
  SoftValueIterationOptions solve = soft;
  solve.deadline = Deadline{};
  IRL_RETURN_IF_ERROR(SolveSoftValueIteration(mdp, w.reward, solve, w.soft, w.values, policy, nullptr));
  double value = 0.0;
  for (std::size_t s = 0; s < states; ++s) value += stats.start[s] * w.values[s];
  for (std::size_t f = 0; f < features; ++f) value -= weights[f] * stats.feature_counts[f];
  *dual = value;
  if (gradient.empty()) return Status::kOk;
  // The visitation lives in w.visitation.current: ComputeDiscountedVisitation uses only .next.
  const std::span<double> visitation = w.visitation.current.first(states);
  IRL_RETURN_IF_ERROR(ComputeDiscountedVisitation(mdp, policy, VisitationOptions{}, w.visitation, visitation, nullptr,
                                                  stats.start));
  IRL_RETURN_IF_ERROR(ExpectedFeatureCounts(mdp, policy, visitation, w.expected));
  for (std::size_t f = 0; f < features; ++f) gradient[f] = w.expected[f] - stats.feature_counts[f];
  return Status::kOk;
}

/// The dual of `options`' form (EvaluateMaxEntDual or EvaluateStationaryMaxEntDual).
[[nodiscard]] inline Status EvaluateMaxEntDual(const MdpView& mdp, const DemonstrationStatistics& stats,
                                               const MaxEntOptions& options, std::span<const double> weights,
                                               MaxEntWorkspace& w, double* dual, std::span<double> gradient) {
  if (options.policy == MaxEntPolicy::kStationary) {
    return EvaluateStationaryMaxEntDual(mdp, stats, options.stationary, weights, w, dual, gradient);
  }
  return EvaluateMaxEntDual(mdp, stats, options.discount, weights, w, dual, gradient);
}

/// Total weight of the matched steps (the horizon for equal, undiscounted trajectories).
[[nodiscard]] inline double TotalStepWeight(const DemonstrationStatistics& stats) {
  double total = 0.0;
  for (const double x : stats.weights()) total += x;
  return total > 0.0 ? total : 1.0;
}

/// The weight of (1/2) |theta|^2 per demonstrated step for a prior of precision `l2`:
/// l2 / (N W) (see the file comment).
[[nodiscard]] inline double L2PerStep(const DemonstrationStatistics& stats, double l2) {
  const double trajectories = stats.trajectories > 0 ? static_cast<double>(stats.trajectories) : 1.0;
  return l2 / (trajectories * TotalStepWeight(stats));
}

/// The objective SolveMaxEnt minimises, J(theta) = L(theta) / W + L2PerStep |theta|^2 / 2 (see
/// the file comment), and its gradient if `gradient` is not empty. Fails as EvaluateMaxEntDual.
[[nodiscard]] inline Status EvaluateMaxEntObjective(const MdpView& mdp, const DemonstrationStatistics& stats,
                                                    const MaxEntOptions& options, std::span<const double> weights,
                                                    MaxEntWorkspace& w, double* objective,
                                                    std::span<double> gradient) {
  const double l2 = options.l2;
  IRL_RETURN_IF_ERROR(EvaluateMaxEntDual(mdp, stats, options, weights, w, objective, gradient));
  const double scale = 1.0 / TotalStepWeight(stats);
  const double lambda = L2PerStep(stats, l2);
  double norm = 0.0;
  for (const double x : weights) norm += x * x;
  *objective = *objective * scale + 0.5 * lambda * norm;
  for (std::size_t f = 0; f < gradient.size(); ++f) gradient[f] = gradient[f] * scale + lambda * weights[f];
  return Status::kOk;
}

/// The time-indexed objective with the given discount and prior (the other options at their
/// defaults).
[[nodiscard]] inline Status EvaluateMaxEntObjective(const MdpView& mdp, const DemonstrationStatistics& stats,
                                                    double discount, double l2, std::span<const double> weights,
                                                    MaxEntWorkspace& w, double* objective,
                                                    std::span<double> gradient) {
  MaxEntOptions options;
  options.discount = discount;
  options.l2 = l2;
  return EvaluateMaxEntObjective(mdp, stats, options, weights, w, objective, gradient);
}

/// MaxEnt IRL: minimises EvaluateMaxEntObjective from the weights passed in (usually zero) with
/// adaptive exponentiated gradient or L-BFGS (options.method); the dual is scaled by
/// 1 / TotalStepWeight so that gradient components are per-step feature differences. On return
/// `weights` holds the best point and the workspace its policy. Fails with kInvalidOptions, kInvalidArgument, kCapacityExceeded or
/// kNumericalFailure.
[[nodiscard]] inline Status SolveMaxEnt(const MdpView& mdp, const DemonstrationStatistics& stats,
                                        const MaxEntOptions& options, MaxEntWorkspace& workspace,
                                        std::span<double> weights, OptimizerSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  if (options.policy == MaxEntPolicy::kStationary && !(mdp.discount < 1.0)) return Status::kInvalidArgument;
  auto objective = [&](std::span<const double> x, double* value, std::span<double> gradient) {
    return EvaluateMaxEntObjective(mdp, stats, options, x, workspace, value, gradient);
  };
  if (options.method == MaxEntOptimizer::kLbfgs) {
    IRL_RETURN_IF_ERROR(MinimizeLbfgs(objective, options.lbfgs, workspace.lbfgs, weights, summary));
  } else {
    IRL_RETURN_IF_ERROR(MinimizeAeg(objective, options.optimizer, workspace.aeg, weights, summary));
  }
  // Leave the policy of the returned weights in the workspace.
  double dual = 0.0;
  return EvaluateMaxEntDual(mdp, stats, options, weights, workspace, &dual, {});
}

}  // namespace irl
