#pragma once
/// \file
/// MaxEnt IRL solved with L-BFGS on Ceres (ceres::GradientProblemSolver), the host layer's exact
/// M-step. It minimises the same objective as the core's SolveMaxEnt, the causal-MaxEnt dual
/// per step with its Gaussian prior (EvaluateMaxEntObjective: L(theta) / W + l2 |theta|^2 / (2 N W),
/// W = TotalStepWeight, N the trajectories), with its exact gradient (Eq. 6.14), so the two solvers can be held
/// against each other. Where the dual has a finite minimiser (a stochastic expert) L-BFGS reaches
/// it in a few dozen dual evaluations where adaptive exponentiated gradient needs hundreds.
///
/// Ceres allocates on every solve (its line search, the L-BFGS history, the summary's strings),
/// so this lives in platform/host and never in the core. Nothing here throws: an allocation
/// failure inside Ceres comes back as Status::kCapacityExceeded.

#include <span>
#include <string>

#include "irl/core/deadline.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/hidden_data_em.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl::host {

/// How SolveMaxEntLbfgs minimises the dual. The tolerances apply to the scaled dual (value and
/// gradient divided by TotalStepWeight), as AegOptions' do.
struct MaxEntLbfgsOptions {
  /// Discount inside the learner's model, as MaxEntOptions::discount; must equal the discount
  /// passed to ComputeDemonstrationStatistics.
  double discount = 1.0;
  /// Precision of the Gaussian prior on the weights, as MaxEntOptions::l2.
  double l2 = MaxEntOptions{}.l2;
  /// The model's form, as MaxEntOptions::policy (the stationary form uses the MDP's discount).
  MaxEntPolicy policy = MaxEntPolicy::kTimeIndexed;
  /// Accepted L-BFGS steps at most (each costs one or a few dual evaluations in its line search).
  int max_iterations = 200;
  /// Converged when the max-norm of the scaled gradient (the largest per-step mismatch between
  /// expected and empirical feature counts) is at most this.
  double gradient_tolerance = 1e-6;
  /// Also converged when a step changes the scaled dual by less than function_tolerance * |L|.
  /// A deterministic expert's dual only approaches its infimum as the weights grow, and this
  /// rule is what ends that solve.
  double function_tolerance = 1e-12;
  /// Also converged when a step is shorter than parameter_tolerance * (|theta| + parameter_tolerance).
  double parameter_tolerance = 1e-12;
  /// Rank of the L-BFGS inverse-Hessian approximation (Ceres' max_lbfgs_rank).
  int memory = 20;
  /// Scale the starting inverse Hessian of every L-BFGS update by s.y / y.y (Oren's
  /// self-scaling; Ceres' use_approximate_eigenvalue_bfgs_scaling). On the random MDPs of the
  /// tests it cuts the dual evaluations to a solve of 1e-8 from about 19 to about 12.
  bool eigenvalue_scaling = true;
  /// Checked before the solve and after every L-BFGS iteration; when it has passed the solve
  /// stops with Termination::kDeadline and the best weights so far.
  Deadline deadline{};

  /// kInvalidOptions unless 0 <= discount <= 1, l2 >= 0, max_iterations >= 1, the tolerances are >= 0
  /// and memory >= 1.
  [[nodiscard]] Status Validate() const;
};

/// How an L-BFGS solve went; the counters compare directly with OptimizerSummary's.
struct MaxEntLbfgsSummary {
  int iterations = 0;            ///< L-BFGS iterations Ceres ran (accepted steps)
  int evaluations = 0;           ///< dual evaluations, with or without the gradient
  int gradient_evaluations = 0;  ///< of those, the ones that also computed the gradient
  double initial_value = 0.0;    ///< scaled dual at the starting weights
  double best_value = 0.0;       ///< scaled dual at the returned weights
  double gradient_norm = 0.0;    ///< max-norm of the scaled gradient at the returned weights
  Termination termination = Termination::kIterationLimit;
  std::string message;           ///< Ceres' reason for stopping (empty if Ceres did not run)

  /// One line: termination, iterations, evaluations, dual and gradient norm, Ceres' message.
  [[nodiscard]] std::string BriefReport() const;
};

/// MaxEnt IRL by L-BFGS: minimises the scaled dual from the weights passed in (usually zero).
/// On return `weights` (F) holds the evaluated point of lowest dual and the workspace its
/// time-indexed policy, as after SolveMaxEnt. Each evaluation is one EvaluateMaxEntDual,
/// O(horizon S A (K + F)); Ceres adds O(memory F) work and allocations per iteration.
/// Fails with kInvalidOptions, kInvalidArgument (weights size, no demonstrated step),
/// kCapacityExceeded (horizon beyond the workspace, or Ceres could not allocate) or
/// kNumericalFailure (the dual is not finite at the starting weights). Reaching the deadline,
/// the iteration limit or a line search that can make no further progress is not a failure:
/// Ceres' outcome maps to `summary->termination` as CONVERGENCE -> kConverged, NO_CONVERGENCE
/// -> kIterationLimit, the deadline callback -> kDeadline, and a failed line search -> kConverged
/// if the gradient at the best point is within gradient_tolerance, else kIterationLimit; Ceres'
/// own words are in `summary->message`.
[[nodiscard]] Status SolveMaxEntLbfgs(const MdpView& mdp, const DemonstrationStatistics& stats,
                                      const MaxEntLbfgsOptions& options, MaxEntWorkspace& workspace,
                                      std::span<double> weights, MaxEntLbfgsSummary* summary);

/// The L-BFGS M-step as Hidden Data EM's MStepHook. Each M-step runs SolveMaxEntLbfgs with
/// `*options`, except that the discount and the deadline are the EM's (HiddenDataEmOptions::m_step
/// .discount and HiddenDataEmOptions::deadline). `options` must outlive the EM solve.
[[nodiscard]] MStepHook LbfgsMStepHook(const MaxEntLbfgsOptions* options);

/// Hidden Data EM (sections 4.3 and 6.3) with the L-BFGS M-step: SolveHiddenDataEm with
/// `em_options`, its M-step replaced by LbfgsMStepHook(&lbfgs). The E-steps, restarts and the
/// choice of the highest-entropy restart are the core's. Fails as SolveHiddenDataEm and
/// SolveMaxEntLbfgs do.
[[nodiscard]] Status SolveHiddenDataEmLbfgs(const MdpView& mdp, const TrajectoryStorage& set,
                                            const HiddenDataEmOptions& em_options,
                                            const MaxEntLbfgsOptions& lbfgs, HiddenDataEmWorkspace& workspace,
                                            std::span<double> weights, HiddenDataEmSummary* summary);

}  // namespace irl::host
