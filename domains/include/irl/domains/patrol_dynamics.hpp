#pragma once
/// \file
/// A patroller's transition function learned from what an observer saw (chapter 5 on the
/// patrol map): the seen transitions' success rates, pooled by the differential-drive mapping's
/// feature sets (irl/domains/patrol.hpp), give the 4 transition features' success
/// probabilities by the exact program (section 5.2.2), and the unintended outcomes choose the
/// error model (Eq. 5.5). `irl patrol --method mirl-star-t-int` and the firmware program both
/// learn through LearnPatrolDynamics, so they learn the same model from the same steps.
/// Allocation-free: the caller gives the constraint buffer, an arena and the positions' scratch.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/status.hpp"
#include "irl/domains/patrol.hpp"
#include "irl/dynamics/error_models.hpp"
#include "irl/dynamics/exact_feature_solver.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// What LearnPatrolDynamics found besides the probabilities.
struct PatrolDynamicsEstimate {
  ObservedTransitionCounts counts{};       ///< the seen transitions and the constraints they pool into
  FeatureProbabilitySummary solve{};       ///< the exact program's summary (left zero when nothing was seen)
  ErrorModelSelection error_model{};       ///< the error models' likelihoods and the most likely one
};

/// Arena bytes LearnPatrolDynamics needs for at most `constraints` pooled constraints (the
/// differential-drive mapping gives at most 4).
[[nodiscard]] constexpr std::size_t PatrolDynamicsBytes(std::int32_t constraints) {
  return ExactFeatureSolverWorkspace::Bytes(kPatrolTransitionFeatures, constraints);
}

/// Writes the patrol map's transition-feature model into `table`: psi = PatrolIntendedNext and
/// the feature set PatrolTransitionFeatureMask of every state-action. O(S A cells).
[[nodiscard]] inline Status BuildPatrolTransitionModel(TransitionFeatureStorage& table) {
  IRL_RETURN_IF_ERROR(table.Reset(kPatrolStates, kPatrolActions, kPatrolTransitionFeatures));
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const auto action = static_cast<PatrolAction>(a);
      IRL_RETURN_IF_ERROR(
          table.Set(s, a, PatrolIntendedNext(s, action), TransitionFeatureMask{PatrolTransitionFeatureMask(s, action)}));
    }
  }
  return Status::kOk;
}

/// Learns from `observed` (any agents' trajectories; pass one agent's to learn its own model):
/// counts the seen transitions into `constraints`, solves the exact program for the 4 features'
/// probabilities into `probabilities` (1 each when no transition was seen) with its workspace
/// carved from `arena` (PatrolDynamicsBytes), and chooses the error model, Nearby States with
/// the states' positions written into `positions` (2 S doubles). Fails with kInvalidArgument on
/// sizes, kCapacityExceeded when `constraints` or the arena is too small, or a solver's status.
[[nodiscard]] inline Status LearnPatrolDynamics(const TransitionFeatureStorage& table, const TrajectoryStorage& observed,
                                                std::span<FeatureConstraint> constraints, Arena& arena,
                                                std::span<double> positions, std::span<double> probabilities,
                                                PatrolDynamicsEstimate* estimate) {
  if (estimate == nullptr || probabilities.size() != static_cast<std::size_t>(kPatrolTransitionFeatures) ||
      positions.size() != 2 * static_cast<std::size_t>(kPatrolStates)) {
    return Status::kInvalidArgument;
  }
  *estimate = PatrolDynamicsEstimate{};
  IRL_RETURN_IF_ERROR(CountFeatureConstraints(table, observed, constraints, &estimate->counts));
  for (double& p : probabilities) p = 1.0;
  if (estimate->counts.constraints > 0) {
    ExactFeatureSolverWorkspace workspace;
    IRL_RETURN_IF_ERROR(workspace.Create(arena, kPatrolTransitionFeatures, estimate->counts.constraints));
    IRL_RETURN_IF_ERROR(SolveFeatureProbabilitiesExact(
        constraints.first(static_cast<std::size_t>(estimate->counts.constraints)), kPatrolTransitionFeatures,
        ExactFeatureSolverOptions{}, workspace, probabilities, &estimate->solve));
  }
  IRL_RETURN_IF_ERROR(PatrolStatePositions(PatrolOptions{}, positions));
  return ChooseErrorModel(table, observed, StatePositions{positions, kPatrolNearbyRadius}, &estimate->error_model);
}

}  // namespace irl
