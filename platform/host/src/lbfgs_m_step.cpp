#include "irl/host/lbfgs_m_step.hpp"

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>
#include <ceres/types.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <new>
#include <string>
#include <vector>

namespace irl::host {
namespace {

/// What the dual's evaluations share with the solve: the problem, the counters, and the
/// evaluated point of lowest dual (Ceres hands back its last accepted iterate only when the
/// solve ends well, so the best point is kept here whatever the outcome).
struct DualState {
  const MdpView* mdp = nullptr;
  const DemonstrationStatistics* stats = nullptr;
  MaxEntWorkspace* workspace = nullptr;
  MaxEntOptions model;  ///< discount, l2 and policy form of the objective
  std::vector<double> best;
  double best_value = 0.0;
  double best_gradient_norm = 0.0;
  bool have_best = false;
  int evaluations = 0;
  int gradient_evaluations = 0;
  Status failure = Status::kOk;  ///< the first evaluation status other than kOk
};

/// The objective of SolveMaxEnt (EvaluateMaxEntObjective: L(theta) / W + (l2 / 2) |theta|^2) and
/// its gradient, as SolveMaxEnt gives them to MinimizeAeg.
/// An evaluation that fails (weights so large that the soft values overflow) reports false, and
/// Ceres' line search then shortens its step.
class ScaledMaxEntDual final : public ceres::FirstOrderFunction {
 public:
  explicit ScaledMaxEntDual(DualState* state) : state_(state) {}

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    DualState& s = *state_;
    const std::size_t n = s.best.size();
    const std::span<const double> x(parameters, n);
    const std::span<double> g = gradient != nullptr ? std::span<double>(gradient, n) : std::span<double>();
    ++s.evaluations;
    if (gradient != nullptr) ++s.gradient_evaluations;
    double value = 0.0;
    Status status = EvaluateMaxEntObjective(*s.mdp, *s.stats, s.model, x, *s.workspace, &value, g);
    double norm = 0.0;
    for (const double component : g) norm = std::fabs(component) > norm ? std::fabs(component) : norm;
    if (status == Status::kOk && !(std::isfinite(value) && std::isfinite(norm))) status = Status::kNumericalFailure;
    if (status != Status::kOk) {
      if (s.failure == Status::kOk) s.failure = status;
      return false;
    }
    *cost = value;
    if (gradient != nullptr && (!s.have_best || value < s.best_value)) {
      s.have_best = true;
      s.best_value = value;
      s.best_gradient_norm = norm;
      for (std::size_t i = 0; i < n; ++i) s.best[i] = parameters[i];
    }
    return true;
  }

  int NumParameters() const override { return static_cast<int>(state_->best.size()); }

 private:
  DualState* state_;
};

/// Ends the solve, keeping its current iterate, once the deadline has passed.
class DeadlineCallback final : public ceres::IterationCallback {
 public:
  explicit DeadlineCallback(const Deadline& deadline) : deadline_(deadline) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& /*summary*/) override {
    return deadline_.Expired() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  Deadline deadline_;
};

/// The core options of the objective that `options` describe.
MaxEntOptions Model(const MaxEntLbfgsOptions& options) {
  MaxEntOptions model;
  model.discount = options.discount;
  model.l2 = options.l2;
  model.policy = options.policy;
  return model;
}

/// Leaves the policy of `weights` in the workspace, as SolveMaxEnt does on return.
Status LeavePolicy(const MdpView& mdp, const DemonstrationStatistics& stats, const MaxEntOptions& model,
                   std::span<const double> weights, MaxEntWorkspace& workspace) {
  double dual = 0.0;
  return EvaluateMaxEntDual(mdp, stats, model, weights, workspace, &dual, {});
}

Status RunCeres(const MdpView& mdp, const DemonstrationStatistics& stats, const MaxEntLbfgsOptions& options,
                MaxEntWorkspace& workspace, std::span<double> weights, MaxEntLbfgsSummary& sum) {
  DualState state;
  state.mdp = &mdp;
  state.stats = &stats;
  state.workspace = &workspace;
  state.model = Model(options);
  state.best.assign(weights.begin(), weights.end());

  ceres::GradientProblemSolver::Options solver;
  solver.line_search_direction_type = ceres::LBFGS;
  solver.line_search_type = ceres::WOLFE;
  solver.max_lbfgs_rank = options.memory;
  solver.use_approximate_eigenvalue_bfgs_scaling = options.eigenvalue_scaling;
  solver.max_num_iterations = options.max_iterations;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.function_tolerance = options.function_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  DeadlineCallback deadline(options.deadline);
  if (options.deadline.watched()) solver.callbacks.push_back(&deadline);
  std::string invalid;
  if (!solver.IsValid(&invalid)) return Status::kInvalidOptions;

  const ceres::GradientProblem problem(new ScaledMaxEntDual(&state));
  std::vector<double> x(weights.begin(), weights.end());
  ceres::GradientProblemSolver::Summary report;
  ceres::Solve(solver, problem, x.data(), &report);

  sum.evaluations = state.evaluations;
  sum.gradient_evaluations = state.gradient_evaluations;
  sum.iterations = report.iterations.empty() ? 0 : static_cast<int>(report.iterations.size()) - 1;
  sum.initial_value = report.initial_cost;
  sum.message = report.message;
  if (!state.have_best) return state.failure != Status::kOk ? state.failure : Status::kNumericalFailure;
  for (std::size_t i = 0; i < weights.size(); ++i) weights[i] = state.best[i];
  sum.best_value = state.best_value;
  sum.gradient_norm = state.best_gradient_norm;
  switch (report.termination_type) {
    case ceres::USER_SUCCESS:  // only the deadline callback ends a solve this way
      sum.termination = Termination::kDeadline;
      break;
    case ceres::NO_CONVERGENCE:
      sum.termination = Termination::kIterationLimit;
      break;
    case ceres::CONVERGENCE:
      sum.termination = Termination::kConverged;
      break;
    case ceres::FAILURE:
    case ceres::USER_FAILURE:
      // The line search found no step that lowers the dual (it is flat to rounding along the
      // search direction): the best point is as good as this solver gets. Whether that counts
      // as converged is the gradient's verdict.
      sum.termination = state.best_gradient_norm <= options.gradient_tolerance ? Termination::kConverged
                                                                               : Termination::kIterationLimit;
      break;
  }
  return Status::kOk;
}

Status LbfgsMStep(const void* context, const MdpView& mdp, const DemonstrationStatistics& stats,
                  const MaxEntOptions& m_step, MaxEntWorkspace& workspace, std::span<double> weights) {
  MaxEntLbfgsOptions options = *static_cast<const MaxEntLbfgsOptions*>(context);
  options.discount = m_step.discount;
  options.l2 = m_step.l2;
  options.policy = m_step.policy;
  options.deadline = m_step.optimizer.deadline;
  return SolveMaxEntLbfgs(mdp, stats, options, workspace, weights, nullptr);
}

}  // namespace

Status MaxEntLbfgsOptions::Validate() const {
  const bool ok = discount >= 0.0 && discount <= 1.0 && l2 >= 0.0 && std::isfinite(l2) && max_iterations >= 1 && gradient_tolerance >= 0.0 &&
                  function_tolerance >= 0.0 && parameter_tolerance >= 0.0 && memory >= 1;
  return ok ? Status::kOk : Status::kInvalidOptions;
}

std::string MaxEntLbfgsSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof line, "L-BFGS %s after %d iterations, %d evaluations (%d with gradient): dual %.12g, |g| %.3g",
                TerminationName(termination), iterations, evaluations, gradient_evaluations, best_value, gradient_norm);
  std::string text = line;
  if (!message.empty()) text += "; " + message;
  return text;
}

Status SolveMaxEntLbfgs(const MdpView& mdp, const DemonstrationStatistics& stats, const MaxEntLbfgsOptions& options,
                        MaxEntWorkspace& workspace, std::span<double> weights, MaxEntLbfgsSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  if (weights.size() != static_cast<std::size_t>(mdp.num_features()) || stats.horizon < 1) {
    return Status::kInvalidArgument;
  }
  if (stats.horizon > workspace.max_horizon) return Status::kCapacityExceeded;
  MaxEntLbfgsSummary local;
  MaxEntLbfgsSummary& sum = summary != nullptr ? *summary : local;
  sum = MaxEntLbfgsSummary{};
  if (weights.empty()) {
    // Nothing to learn: the dual is a constant.
    sum.termination = Termination::kConverged;
    double objective = 0.0;
    IRL_RETURN_IF_ERROR(
        EvaluateMaxEntObjective(mdp, stats, Model(options), weights, workspace, &objective, {}));
    sum.initial_value = sum.best_value = objective;
    return Status::kOk;
  }
  if (options.deadline.Expired()) {
    sum.termination = Termination::kDeadline;
  } else {
    try {
      IRL_RETURN_IF_ERROR(RunCeres(mdp, stats, options, workspace, weights, sum));
    } catch (const std::bad_alloc&) {
      return Status::kCapacityExceeded;
    }
  }
  return LeavePolicy(mdp, stats, Model(options), weights, workspace);
}

MStepHook LbfgsMStepHook(const MaxEntLbfgsOptions* options) {
  MStepHook hook;
  hook.solve = &LbfgsMStep;
  hook.context = options;
  return hook;
}

Status SolveHiddenDataEmLbfgs(const MdpView& mdp, const TrajectoryStorage& set, const HiddenDataEmOptions& em_options,
                              const MaxEntLbfgsOptions& lbfgs, HiddenDataEmWorkspace& workspace,
                              std::span<double> weights, HiddenDataEmSummary* summary) {
  IRL_RETURN_IF_ERROR(lbfgs.Validate());
  HiddenDataEmOptions options = em_options;
  options.m_step_hook = LbfgsMStepHook(&lbfgs);
  return SolveHiddenDataEm(mdp, set, options, workspace, weights, summary);
}

}  // namespace irl::host
