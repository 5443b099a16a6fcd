#pragma once
/// \file
/// A patroller's transition function learned from what an observer saw (chapter 5 on the
/// patrol map): the seen transitions' success rates, pooled by the differential-drive mapping's
/// feature sets (irl/domains/patrol.hpp), give the 4 transition features' success
/// probabilities by the exact program (section 5.2.2), and the unintended outcomes choose the
/// error model (Eq. 5.5); beyond the dissertation, a Beta prior on the rates and constraints
/// weighed by their attempts (PatrolDynamicsOptions). `irl patrol --method mirl-star-t-int` and
/// the firmware program both learn through LearnPatrolDynamics, so they learn the same model
/// from the same steps.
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

/// The pseudo-count of the Beta prior LearnPatrolDynamics puts on the observed success rate of
/// every feature set but the floor's (AddRatePrior): the Jeffreys prior, Beta(1/2, 1/2). The
/// observer's log has about 90 steps of a patroller, of which a handful are turns, and a turn
/// seen three times that succeeded three times has a rate of exactly 1, which pins its wheel,
/// navigation and floor at 1 and so every forward move at 1, whatever the forward moves seen
/// (on the attempt of `irl patrol --seed 3 --observability 1 --damaged-wheel 0.5`, the sound
/// patroller's 8 failures in 77 forward moves). The floor-only set (Stop, Forward into a wall)
/// keeps its rate as seen: its intended outcome is to stay, so under the Stop error model its
/// failures cannot be seen. docs/reproduction.md (R14, R15) gives the effect on the patrol.
inline constexpr double kPatrolTransitionPrior = 0.5;

/// How LearnPatrolDynamics turns the counts into a program.
struct PatrolDynamicsOptions {
  /// The Beta prior's pseudo-count on each constraint's rate but the floor-only set's; 0: the
  /// rates as seen (Eq. 5.3).
  double prior = kPatrolTransitionPrior;
  /// Weigh each constraint's misfit by its attempts (ExactFeatureSolverOptions); false: alike,
  /// as the dissertation's L' does.
  bool weight_by_attempts = true;

  /// The dissertation's program: the rates as seen, every constraint weighed alike.
  [[nodiscard]] static constexpr PatrolDynamicsOptions AsSeen() { return PatrolDynamicsOptions{0.0, false}; }
};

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
/// counts the seen transitions into `constraints` (the counts as seen go to estimate->counts,
/// the constraints but the floor-only one get `options.prior`'s pseudo-counts), solves the exact program for the 4
/// features' probabilities into `probabilities` (1 each when no transition was seen) with its workspace
/// carved from `arena` (PatrolDynamicsBytes), and chooses the error model, Nearby States with
/// the states' positions written into `positions` (2 S doubles). Fails with kInvalidArgument on
/// sizes or a negative or non-finite prior, kCapacityExceeded when `constraints` or the arena is too small, or a solver's status.
[[nodiscard]] inline Status LearnPatrolDynamics(const TransitionFeatureStorage& table, const TrajectoryStorage& observed,
                                                std::span<FeatureConstraint> constraints, Arena& arena,
                                                std::span<double> positions, std::span<double> probabilities,
                                                PatrolDynamicsEstimate* estimate,
                                                const PatrolDynamicsOptions& options = {}) {
  if (estimate == nullptr || probabilities.size() != static_cast<std::size_t>(kPatrolTransitionFeatures) ||
      positions.size() != 2 * static_cast<std::size_t>(kPatrolStates) || !(options.prior >= 0.0) ||
      !IsFinite(options.prior)) {
    return Status::kInvalidArgument;
  }
  *estimate = PatrolDynamicsEstimate{};
  IRL_RETURN_IF_ERROR(CountFeatureConstraints(table, observed, constraints, &estimate->counts));
  for (double& p : probabilities) p = 1.0;
  if (estimate->counts.constraints > 0) {
    const std::span<FeatureConstraint> used = constraints.first(static_cast<std::size_t>(estimate->counts.constraints));
    // The floor-only set is Stop's and a Forward into a wall's, whose intended outcome is to
    // stay: under the Stop error model a failure there looks like a success, so its rate of 1
    // says nothing about the floor and keeps no prior (it pins the floor at 1, as section 5.4's
    // reduction does).
    const auto floor = static_cast<TransitionFeatureMask>(PatrolTransitionFeatureMask(0, PatrolAction::kStop));
    for (FeatureConstraint& c : used) {
      if (c.features != floor) IRL_RETURN_IF_ERROR(AddRatePrior(std::span<FeatureConstraint>(&c, 1), options.prior));
    }
    ExactFeatureSolverOptions solver;
    solver.weight_by_attempts = options.weight_by_attempts;
    ExactFeatureSolverWorkspace workspace;
    IRL_RETURN_IF_ERROR(workspace.Create(arena, kPatrolTransitionFeatures, estimate->counts.constraints));
    IRL_RETURN_IF_ERROR(
        SolveFeatureProbabilitiesExact(used, kPatrolTransitionFeatures, solver, workspace, probabilities, &estimate->solve));
  }
  IRL_RETURN_IF_ERROR(PatrolStatePositions(PatrolOptions{}, positions));
  return ChooseErrorModel(table, observed, StatePositions{positions, kPatrolNearbyRadius}, &estimate->error_model);
}

}  // namespace irl
