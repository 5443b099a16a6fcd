// R8, R9: the stochastic M-steps' error and time.
#include "trials_support.hpp"

namespace irl::experiments {

namespace {

/// RunMStepTrial on an MDP with kStates states (its storage is sized at compile time).
template <int kStates>
MStepOutcome MStepTrialOn(const MStepTrial& setup, std::uint64_t seed) {
  constexpr int kActions = 4;
  constexpr int kFeatures = kStates * kActions;
  MStepOutcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.metrics = LearningMetrics{kNan, kNan};
    outcome.seconds = kNan;
    outcome.m_step_seconds = kNan;
    outcome.cpu_seconds = kNan;
    outcome.m_step_cpu_seconds = kNan;
    return outcome;
  };
  if (setup.occluded_states < 0 || setup.occluded_states > kStates || setup.trajectories < 1 || setup.length < 1 ||
      setup.em_iterations < 1 || setup.sgd_iterations < 1 || !(setup.weight_tolerance >= 0.0)) {
    return fail(Status::kInvalidArgument);
  }
  RandomMdpOptions options;
  options.states = kStates;
  options.actions = kActions;
  options.features = kFeatures;
  options.feature_density = 0.0;  // the indicators are set below
  auto storage = std::make_unique<FixedMdp<kStates, kActions, 3, kFeatures>>();
  std::vector<double> true_weights(static_cast<std::size_t>(kFeatures));
  Rng problem_rng(SeedStream(seed, 1));
  Status status = GenerateRandomMdp(options, problem_rng, *storage, true_weights);
  for (std::int32_t s = 0; s < kStates && status == Status::kOk; ++s) {
    for (std::int32_t a = 0; a < kActions && status == Status::kOk; ++a) {
      status = storage->SetFeature(s, a, s * kActions + a, 1.0);
    }
  }
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = storage->view();
  std::vector<double> true_reward(mdp.sizes.rows());
  std::vector<std::int32_t> expert;
  if ((status = ComputeReward(mdp, true_weights, true_reward)) != Status::kOk ||
      (status = OptimalPolicy(mdp, true_weights, &expert)) != Status::kOk) {
    return fail(status);
  }
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, expert, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return fail(status);
  }
  // As R2: the first `occluded_states` states of a random permutation are hidden.
  std::vector<std::int32_t> order(static_cast<std::size_t>(kStates));
  for (std::size_t s = 0; s < order.size(); ++s) order[s] = static_cast<std::int32_t>(s);
  Rng occlusion_rng(SeedStream(seed, 3));
  for (std::size_t i = order.size() - 1; i > 0; --i) {
    const std::size_t j = occlusion_rng.UniformBelow(static_cast<std::uint32_t>(i + 1));
    std::swap(order[i], order[j]);
  }
  std::vector<std::uint8_t> hidden(order.size(), 0);
  for (int k = 0; k < setup.occluded_states; ++k) {
    hidden[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = 1;
  }
  if ((status = OccludeStates(hidden, *demonstrations)) != Status::kOk) return fail(status);
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);

  const int length = setup.length;
  const GibbsOptions gibbs_defaults;
  const std::int32_t steps = demonstrations->total_steps();
  Memory memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, length, steps, gibbs_defaults.block_length));
  HiddenDataEmWorkspace workspace;
  if ((status = workspace.Create(memory.arena(), mdp.sizes, length, steps, gibbs_defaults.block_length)) !=
      Status::kOk) {
    return fail(status);
  }
  HiddenDataEmOptions em;
  setup.e_step->ApplyTo(em);
  setup.method->ApplyTo(em);
  em.stochastic.iterations = setup.sgd_iterations;
  em.stochastic.policy = setup.sgd_policy;
  em.stochastic.visitation = setup.sgd_visitation;
  em.m_step.l2 = setup.l2;
  em.restarts = 1;
  em.max_iterations = setup.em_iterations;
  em.weight_tolerance = setup.weight_tolerance;
  em.hidden_candidates = hidden;
  em.seed = SeedStream(seed, 4);
  em.gibbs.seed = SeedStream(seed, 5);
  std::vector<double> weights(static_cast<std::size_t>(kFeatures), 0.0);
  HiddenDataEmSummary summary;
  const Stopwatch clock;
  const ThreadCpuStopwatch cpu;
  status = SolveHiddenDataEm(mdp, *demonstrations, em, workspace, weights, &summary);
  outcome.seconds = clock.Seconds();
  outcome.cpu_seconds = cpu.Seconds();
  outcome.em_iterations = summary.iterations;
  if (status != Status::kOk) return fail(status);
  if (setup.method->stochastic()) {
    // One more M-step on its own, from the learned weights against the last E-step's marginals.
    StochasticMStepOptions sgd = em.stochastic;
    std::vector<double> again = weights;
    const std::span<const double> marginals =
        std::span<const double>(workspace.step_marginals).first(mdp.sizes.rows() * static_cast<std::size_t>(length));
    const Stopwatch m_clock;
    const ThreadCpuStopwatch m_cpu;
    OptimizerSummary m_summary;
    status = SolveStochasticMStep(mdp, marginals, workspace.stats.entries(), length, sgd, workspace.maxent, workspace.stochastic, again,
                                  &m_summary);
    outcome.m_step_seconds = m_clock.Seconds();
    outcome.m_step_cpu_seconds = m_cpu.Seconds();
    outcome.m_step_visitation_steps = m_summary.visitation_steps;
    outcome.m_step_policy_sweeps = m_summary.policy_sweeps;
    if (status != Status::kOk) return fail(status);
  } else {
    outcome.m_step_seconds = kNan;
    outcome.m_step_cpu_seconds = kNan;
  }
  if ((status = Score(mdp, true_reward, weights, &outcome.metrics)) != Status::kOk) return fail(status);
  return outcome;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

MStepOutcome RunMStepTrial(const MStepTrial& setup, std::uint64_t seed) {
  switch (setup.states) {
    case 6: return MStepTrialOn<6>(setup, seed);
    case 25: return MStepTrialOn<25>(setup, seed);
    default: {
      MStepOutcome outcome;
      outcome.status = Status::kInvalidArgument;
      outcome.metrics = LearningMetrics{kNan, kNan};
      outcome.seconds = kNan;
      outcome.m_step_seconds = kNan;
      outcome.cpu_seconds = kNan;
      outcome.m_step_cpu_seconds = kNan;
      return outcome;
    }
  }
}

}  // namespace irl::experiments
