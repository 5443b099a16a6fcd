#pragma once
/// \file
/// The exact maximum-entropy program over transition-feature probabilities (Eq. 5.3, section
/// 5.3) on Ceres, as the host's reference for the core's SolveFeatureProbabilitiesExact.
///
/// The same program and the same penalised objective: after the core's reduction (features in
/// no constraint, or in one with q = 1, are fixed at 1), with p the free probabilities,
/// g_i = log((1 - p_i) / p_i), c_{j,i} = prod_{k in xi_j, k != i} p_k, e_j = prod_{k in xi_j} p_k - q_j,
///   L'_mu(p) = min_v ( |g + M v|^2 + epsilon |v|^2 ) + mu sum_j w_j e_j^2,
/// M_{i,j} = c_{j,i}, epsilon = ridge x mean diagonal of M M^T. The multipliers are eliminated
/// the same way (v* = -M^T (M M^T + epsilon I)^{-1} g), so L'_mu is a sum of squares of
/// F + 2m residuals: r = g + M v*, sqrt(epsilon) v*, sqrt(mu w_j) e_j. Ceres minimises it as a
/// bounded least-squares problem (Levenberg-Marquardt, dense QR, derivatives by automatic
/// differentiation) over p itself, with the parameter bounds lower_bound <= p_i <= 1 - 1e-12,
/// where the core uses the logistic map onto the open box instead. The penalty schedule is the
/// core's: mu grows by `penalty_growth` per round from `initial_penalty` until the constraints
/// are met within `constraint_tolerance`, mu reaches `max_penalty`, or a round moves no
/// probability by more than 1e-10.

#include <cstdint>
#include <span>

#include "irl/core/status.hpp"
#include "irl/dynamics/feature_program.hpp"
#include "irl/dynamics/transition_features.hpp"

namespace irl::host {

/// Settings of SolveFeatureProbabilitiesCeres; the defaults match ExactFeatureSolverOptions.
struct CeresFeatureSolverOptions {
  double lower_bound = 0.0;        ///< l: Pr(tau) in [l, 1); in [0, 0.5] (Eq. 5.3's full range by default)
  double initial_penalty = 1.0;    ///< mu of the first round
  double penalty_growth = 10.0;    ///< factor on mu between rounds, > 1
  double max_penalty = 1e8;        ///< last round's mu
  double constraint_tolerance = 1e-9;  ///< done when max_j |prod - q_j| is at most this
  double multiplier_ridge = 1e-10;  ///< epsilon, relative to the mean diagonal of M M^T
  int max_iterations = 500;         ///< Levenberg-Marquardt iterations per round
  bool weight_by_attempts = false;  ///< w_j proportional to the constraint's attempts

  [[nodiscard]] Status Validate() const;
};

/// Maximum-entropy transition-feature probabilities by the exact program on Ceres: writes
/// Pr(tau) for every feature into `probabilities` (features entries). `summary` (optional) gets
/// Levenberg-Marquardt iterations (`iterations`), penalty rounds, the final L'_mu, the residual
/// and the reduction's counts. Allocates. O(rounds x iterations x (F / 4) (m |xi| + F^3)).
/// Fails with kInvalidOptions, kInvalidArgument / kBadProbability (constraints, sizes, as the
/// core solver), or kNumericalFailure if Ceres reports a failed solve.
[[nodiscard]] Status SolveFeatureProbabilitiesCeres(std::span<const FeatureConstraint> constraints,
                                                    std::int32_t features, const CeresFeatureSolverOptions& options,
                                                    std::span<double> probabilities,
                                                    FeatureProbabilitySummary* summary);

}  // namespace irl::host
