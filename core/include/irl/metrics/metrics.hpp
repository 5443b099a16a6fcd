#pragma once
/// \file
/// How well a learned reward reproduces the expert (section 2.6): Inverse Learning Error,
/// ILE = || V^{pi*} - V^{pi_L} ||_1 with both values under the true reward on the expert's MDP
/// (Choi and Kim; section 2.6.1), and Learned Behavior Accuracy, the share of states where the
/// learned policy's action is optimal under the true reward.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/status.hpp"
#include "irl/solvers/policy_evaluation.hpp"
#include "irl/solvers/value_iteration.hpp"

namespace irl {

/// Everything the metrics need beyond their inputs.
struct MetricsWorkspace {
  ValueIterationWorkspace value_iteration{};
  PolicyEvaluationWorkspace evaluation{};
  std::span<double> optimal_values{};   ///< V^{pi*}, S
  std::span<double> learned_values{};   ///< V^{pi_L}, S
  std::span<double> q{};                ///< Q* under the true reward, S * A
  std::span<std::int32_t> optimal_policy{};  ///< pi*, S

  /// `method`: how both policies are evaluated (kDense: exact, S^2 memory; kIterative: sparse).
  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t states, std::int32_t actions,
                                                   PolicyEvaluationMethod method = PolicyEvaluationMethod::kDense) {
    const auto n = static_cast<std::size_t>(states);
    return ValueIterationWorkspace::Bytes(states) + PolicyEvaluationWorkspace::Bytes(states, method) +
           2 * ArenaBytes<double>(n) + ArenaBytes<double>(n * static_cast<std::size_t>(actions)) +
           ArenaBytes<std::int32_t>(n);
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t states, std::int32_t actions,
                              PolicyEvaluationMethod method = PolicyEvaluationMethod::kDense) {
    const auto n = static_cast<std::size_t>(states);
    IRL_RETURN_IF_ERROR(value_iteration.Create(arena, states));
    IRL_RETURN_IF_ERROR(evaluation.Create(arena, states, method));
    optimal_values = arena.Allocate<double>(n);
    learned_values = arena.Allocate<double>(n);
    q = arena.Allocate<double>(n * static_cast<std::size_t>(actions));
    optimal_policy = arena.Allocate<std::int32_t>(n);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

struct LearningMetrics {
  double ile = 0.0;  ///< inverse learning error, >= 0
  double lba = 0.0;  ///< learned behavior accuracy in [0, 1]
  /// How the two policy evaluations ended, the worse of the two: always kConverged for the
  /// dense method; kIterationLimit or kDeadline when the iterative one stopped early, and then
  /// `ile` is not to be trusted.
  Termination evaluation = Termination::kConverged;
};

/// Relative tolerance within which an action's Q counts as optimal (ties in symmetric domains).
inline constexpr double kOptimalActionTolerance = 1e-8;

namespace detail {

inline Status PrepareOptimal(const MdpView& mdp, std::span<const double> true_reward,
                             MetricsWorkspace& w) {
  ValueIterationOptions options;
  IRL_RETURN_IF_ERROR(SolveValueIteration(mdp, true_reward, options, w.value_iteration,
                                          w.optimal_values, w.optimal_policy, nullptr));
  IRL_RETURN_IF_ERROR(ComputeQValues(mdp, true_reward, w.optimal_values, w.q));
  // V^{pi*} by the same evaluation as the learned policy, so ILE(pi*) is exactly 0.
  return EvaluatePolicy(mdp, true_reward, std::span<const std::int32_t>(w.optimal_policy),
                        w.evaluation, w.optimal_values);
}

inline double OneNormDifference(std::span<const double> a, std::span<const double> b) {
  double sum = 0.0;
  for (std::size_t s = 0; s < a.size(); ++s) sum += Abs(a[s] - b[s]);
  return sum;
}

inline bool IsOptimalAction(const MdpView& mdp, std::span<const double> q, std::int32_t s,
                            std::int32_t action) {
  double best = -std::numeric_limits<double>::infinity();
  for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
    if (mdp.IsApplicable(s, a) && q[mdp.Row(s, a)] > best) best = q[mdp.Row(s, a)];
  }
  return action >= 0 && action < mdp.num_actions() && mdp.IsApplicable(s, action) &&
         q[mdp.Row(s, action)] >= best - kOptimalActionTolerance * (1.0 + Abs(best));
}

}  // namespace detail

/// ILE and LBA of a deterministic learned policy against the true reward. Requires discount < 1.
/// Value iteration plus two policy evaluations by the workspace's method (O(S^3) each for kDense).
[[nodiscard]] inline Status EvaluateLearnedPolicy(const MdpView& mdp, std::span<const double> true_reward,
                                                  std::span<const std::int32_t> learned_policy,
                                                  MetricsWorkspace& workspace, LearningMetrics* metrics) {
  IRL_RETURN_IF_ERROR(ValidateDeterministicPolicy(mdp, learned_policy));
  IRL_RETURN_IF_ERROR(detail::PrepareOptimal(mdp, true_reward, workspace));
  const Termination optimal = workspace.evaluation.termination;
  IRL_RETURN_IF_ERROR(EvaluatePolicy(mdp, true_reward, learned_policy, workspace.evaluation,
                                     workspace.learned_values));
  metrics->evaluation = optimal != Termination::kConverged ? optimal : workspace.evaluation.termination;
  std::int32_t agree = 0;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    agree += detail::IsOptimalAction(mdp, workspace.q, s, learned_policy[static_cast<std::size_t>(s)]) ? 1 : 0;
  }
  metrics->ile = detail::OneNormDifference(workspace.optimal_values, workspace.learned_values);
  metrics->lba = static_cast<double>(agree) / static_cast<double>(mdp.num_states());
  return Status::kOk;
}

/// ILE and LBA of a stochastic learned policy: ILE evaluates the stochastic policy itself; LBA
/// takes its most probable action in each state.
[[nodiscard]] inline Status EvaluateLearnedPolicy(const MdpView& mdp, std::span<const double> true_reward,
                                                  std::span<const double> learned_policy,
                                                  MetricsWorkspace& workspace, LearningMetrics* metrics) {
  IRL_RETURN_IF_ERROR(ValidateStochasticPolicy(mdp, learned_policy));
  IRL_RETURN_IF_ERROR(detail::PrepareOptimal(mdp, true_reward, workspace));
  const Termination optimal = workspace.evaluation.termination;
  IRL_RETURN_IF_ERROR(EvaluatePolicy(mdp, true_reward, learned_policy, workspace.evaluation,
                                     workspace.learned_values));
  metrics->evaluation = optimal != Termination::kConverged ? optimal : workspace.evaluation.termination;
  std::int32_t agree = 0;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    std::int32_t best = kHidden;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (!mdp.IsApplicable(s, a)) continue;
      if (best == kHidden || learned_policy[mdp.Row(s, a)] > learned_policy[mdp.Row(s, best)]) best = a;
    }
    agree += detail::IsOptimalAction(mdp, workspace.q, s, best) ? 1 : 0;
  }
  metrics->ile = detail::OneNormDifference(workspace.optimal_values, workspace.learned_values);
  metrics->lba = static_cast<double>(agree) / static_cast<double>(mdp.num_states());
  return Status::kOk;
}

}  // namespace irl
