// R6: exact against sampled E-steps, time to learn and to run one E-step.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------

EStepTimingOutcome RunEStepTimingTrial(const EStepTimingTrial& setup, std::uint64_t seed) {
  EStepTimingOutcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.seconds = kNan;
    outcome.e_step_seconds = kNan;
    outcome.metrics = LearningMetrics{kNan, kNan};
    return outcome;
  };
  if (setup.trajectories < 1 || setup.length < 1 || setup.em_iterations < 1 ||
      !(setup.hide_probability >= 0.0 && setup.hide_probability <= 1.0)) {
    return fail(Status::kInvalidArgument);
  }
  auto problem = std::make_unique<FugitiveProblem>();
  Status status = MakeFugitiveProblem(problem.get());
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = problem->mdp();
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, problem->policy, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return fail(status);
  }
  Rng occlusion_rng(SeedStream(seed, 3));
  const double pairs = static_cast<double>(mdp.num_states()) * static_cast<double>(mdp.num_actions());
  for (std::int32_t i = 0; i < demonstrations->size(); ++i) {
    int hidden = 0;
    for (Step& x : demonstrations->MutableTrajectory(i)) {
      if (occlusion_rng.NextDouble() < setup.hide_probability) {
        x = Step{};
        ++hidden;
      }
    }
    outcome.completions += std::pow(pairs, hidden);
  }
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);

  const int length = setup.length;
  const std::int32_t steps = demonstrations->total_steps();
  const GibbsOptions gibbs_defaults;
  Memory memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, length, steps, gibbs_defaults.block_length));
  HiddenDataEmWorkspace workspace;
  if ((status = workspace.Create(memory.arena(), mdp.sizes, length, steps, gibbs_defaults.block_length)) !=
      Status::kOk) {
    return fail(status);
  }
  HiddenDataEmOptions options;
  setup.method->ApplyTo(options);
  options.restarts = 1;
  options.max_iterations = setup.em_iterations;
  options.weight_tolerance = 0.0;  // a fixed number of iterations
  options.seed = SeedStream(seed, 4);
  options.gibbs.seed = SeedStream(seed, 5);
  options.max_completions = setup.max_completions;
  options.deadline = platform::DeadlineAfterSeconds(setup.time_limit_seconds);
  std::vector<double> weights(kFugitiveFeatures, 0.0);
  HiddenDataEmSummary summary;
  const Stopwatch clock;
  status = SolveHiddenDataEm(mdp, *demonstrations, options, workspace, weights, &summary);
  const double seconds = clock.Seconds();
  outcome.em_iterations = summary.iterations;
  if (status == Status::kCapacityExceeded && setup.method->e_step == EStepMethod::kEnumeration) {
    outcome.cap = "size";
    return fail(status);
  }
  if (status != Status::kOk) return fail(status);
  outcome.seconds = seconds;
  if (summary.termination == Termination::kDeadline) {
    outcome.cap = "time";
    outcome.e_step_seconds = kNan;
  } else {
    // One more E-step at the learned weights, on its own: the policy SolveHiddenDataEm left.
    EStepModel model;
    model.policy = std::span<const double>(workspace.maxent.policy).first(mdp.sizes.rows() * static_cast<std::size_t>(length));
    EStepOutput out;
    out.stats = &workspace.stats;
    const Stopwatch e_clock;
    switch (setup.method->e_step) {
      case EStepMethod::kEnumeration:
        status = ExpectationByEnumeration(mdp, *demonstrations, model, setup.max_completions, workspace.e_step, out);
        break;
      case EStepMethod::kForwardBackward:
        status = ExpectationByForwardBackward(mdp, *demonstrations, model, workspace.e_step, out);
        break;
      case EStepMethod::kGibbs: {
        const GibbsOptions& gibbs = options.gibbs;
        GibbsSummary gibbs_summary;
        status = ExpectationByGibbs(mdp, *demonstrations, model, gibbs, workspace.gibbs, out, &gibbs_summary);
        outcome.gibbs_draws = gibbs_summary.node_draws;
        break;
      }
    }
    outcome.e_step_seconds = e_clock.Seconds();
    if (status != Status::kOk) return fail(status);
  }
  if ((status = Score(mdp, problem->reward, weights, &outcome.metrics)) != Status::kOk) return fail(status);
  return outcome;
}

}  // namespace irl::experiments
