// R1, R2 (random MDPs, by trajectories and by occlusion) and the L2 sweep.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------

LearningOutcome RunRandomMdpTrial(const RandomMdpTrial& setup, std::uint64_t seed) {
  LearningOutcome outcome;
  auto problem = std::make_unique<RandomMdpProblem>();
  if (setup.occluded_states < 0 || setup.occluded_states > problem->options.states || setup.trajectories < 1 ||
      setup.length < 1) {
    return Failed(Status::kInvalidArgument, outcome);
  }
  Status status = MakeRandomMdpProblem(seed, problem.get());
  if (status != Status::kOk) return Failed(status, outcome);
  const MdpView mdp = problem->mdp();
  const std::vector<double>& true_reward = problem->true_reward;
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, problem->optimal, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return Failed(status, outcome);
  }
  std::vector<std::uint8_t> hidden;
  std::vector<std::uint8_t> observed;
  R2Occlusion(seed, problem->options.states, setup.occluded_states, &hidden, &observed);
  if ((status = OccludeStates(hidden, *demonstrations)) != Status::kOk) return Failed(status, outcome);
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);
  const Stopwatch clock;
  status = LearnIrlStar(mdp, *demonstrations, observed, setup.length, 0, setup.irl_star_start, SeedStream(seed, 4), &outcome.weights,
                        &outcome.iterations);
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return Failed(status, outcome);
  if ((status = Score(mdp, true_reward, outcome.weights, &outcome.metrics)) != Status::kOk) {
    return Failed(status, outcome);
  }
  return outcome;
}

// ---------------------------------------------------------------------------------------------

namespace {

/// Hidden Data EM as `irl learn --algorithm hdem-exact|hdem-gibbs` runs it: HiddenDataEmOptions'
/// defaults but for the E-step, the restarts, the L2 weight, the candidates and the seeds.
/// Sets the learned weights, the EM iterations over all restarts and the kept restart's entropy.
Status LearnHiddenDataEmWithL2(const MdpView& mdp, const TrajectoryStorage& set, const host::LearnerEntry& e_step, int restarts,
                               double l2, std::span<const std::uint8_t> candidates, int max_length,
                               std::uint64_t seed, std::uint64_t gibbs_seed, std::vector<double>* weights,
                               int* iterations, double* entropy) {
  HiddenDataEmOptions options;
  e_step.ApplyTo(options);
  options.restarts = restarts;
  options.m_step.l2 = l2;
  options.hidden_candidates = candidates;
  options.seed = seed;
  options.gibbs.seed = gibbs_seed;
  const bool sampled = e_step.sampled();
  const std::int32_t chain_steps = sampled ? set.total_steps() : 0;
  const int block = sampled ? options.gibbs.block_length : 0;
  Memory memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, max_length, chain_steps, block));
  HiddenDataEmWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), mdp.sizes, max_length, chain_steps, block));
  weights->assign(static_cast<std::size_t>(mdp.num_features()), 0.0);
  HiddenDataEmSummary summary;
  IRL_RETURN_IF_ERROR(SolveHiddenDataEm(mdp, set, options, workspace, *weights, &summary));
  *iterations = summary.iterations;
  *entropy = summary.best_entropy;
  return Status::kOk;
}

double MaxAbs(const std::vector<double>& values) {
  double m = 0.0;
  for (const double v : values) m = std::fabs(v) > m ? std::fabs(v) : m;
  return m;
}

}  // namespace

L2Outcome RunL2Trial(const L2Trial& setup, std::uint64_t seed) {
  L2Outcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.metrics = LearningMetrics{kNan, kNan};
    outcome.max_abs_weight = kNan;
    outcome.entropy = kNan;
    outcome.second_seed_ile = kNan;
    return outcome;
  };
  auto problem = std::make_unique<RandomMdpProblem>();
  if (setup.occluded_states < 0 || setup.occluded_states > problem->options.states || setup.trajectories < 1 ||
      setup.length < 1 || setup.restarts < 1 || !(setup.l2 >= 0.0 && std::isfinite(setup.l2))) {
    return fail(Status::kInvalidArgument);
  }
  Status status = MakeRandomMdpProblem(seed, problem.get());
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = problem->mdp();
  // The expert's policy as S x A rows: the optimal one's, or the soft-max policy of soft value
  // iteration on the true reward at the MDP's discount (what `irl sample --expert soft` draws from).
  std::vector<double> expert(mdp.sizes.rows());
  if (setup.expert == ExpertKind::kOptimal) {
    status = DeterministicToStochastic(mdp, problem->optimal, expert);
  } else {
    Memory memory(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
    SoftValueIterationWorkspace soft;
    std::vector<double> values(static_cast<std::size_t>(mdp.num_states()));
    status = soft.Create(memory.arena(), mdp.num_states(), mdp.num_actions());
    if (status == Status::kOk) {
      status = SolveSoftValueIteration(mdp, problem->true_reward, SoftValueIterationOptions{}, soft, values, expert,
                                       nullptr);
    }
  }
  if (status != Status::kOk) return fail(status);
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SamplePolicy(mdp, expert, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return fail(status);
  }
  std::vector<std::uint8_t> hidden;
  std::vector<std::uint8_t> observed;
  R2Occlusion(seed, problem->options.states, setup.occluded_states, &hidden, &observed);
  if ((status = OccludeStates(hidden, *demonstrations)) != Status::kOk) return fail(status);
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);

  const int length = setup.length;
  double bound = 0.0;  // the optimiser's bound on |weight|; 0: none
  const Stopwatch clock;
  switch (setup.method) {
    case L2Method::kMaxEntDrop:
      bound = MaxEntOptions{}.optimizer.max_magnitude;
      status = LearnMaxEnt(mdp, *demonstrations, HiddenSteps::kDropHidden, length, &outcome.weights,
                           &outcome.iterations, setup.l2, &outcome.entropy);
      break;
    case L2Method::kIrlStar:
      outcome.entropy = kNan;
      status = LearnIrlStar(mdp, *demonstrations, observed, length, 0, IrlStarStart::kZero, SeedStream(seed, 4),
                            &outcome.weights, &outcome.iterations);
      break;
    case L2Method::kHdemExact:
    case L2Method::kHdemGibbs:
      bound = HiddenDataEmOptions{}.m_step.optimizer.max_magnitude;
      status = LearnHiddenDataEmWithL2(
          mdp, *demonstrations,
          *RegistryLearner(setup.method == L2Method::kHdemExact ? "hdem-exact" : "hdem-gibbs"),
          setup.restarts, setup.l2, hidden, length, SeedStream(seed, 4), SeedStream(seed, 5), &outcome.weights,
          &outcome.iterations, &outcome.entropy);
      break;
  }
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return fail(status);
  outcome.max_abs_weight = MaxAbs(outcome.weights);
  outcome.at_cap = bound > 0.0 && outcome.max_abs_weight >= bound;
  if ((status = Score(mdp, problem->true_reward, outcome.weights, &outcome.metrics)) != Status::kOk) {
    return fail(status);
  }
  outcome.second_seed_ile = kNan;
  if (setup.method == L2Method::kHdemExact) {
    // The same learner from a second seed: other starting weights for every restart.
    std::vector<double> second;
    int iterations = 0;
    double entropy = 0.0;
    status = LearnHiddenDataEmWithL2(mdp, *demonstrations, *RegistryLearner("hdem-exact"), setup.restarts, setup.l2,
                                     hidden, length, SeedStream(seed, 6), SeedStream(seed, 5), &second, &iterations,
                                     &entropy);
    std::vector<std::int32_t> first_policy;
    std::vector<std::int32_t> second_policy;
    LearningMetrics second_metrics{};
    if (status == Status::kOk) status = OptimalPolicy(mdp, outcome.weights, &first_policy);
    if (status == Status::kOk) status = OptimalPolicy(mdp, second, &second_policy);
    if (status == Status::kOk) status = Score(mdp, problem->true_reward, second, &second_metrics);
    if (status != Status::kOk) return fail(status);
    outcome.second_seed_same_policy = first_policy == second_policy;
    outcome.second_seed_ile = second_metrics.ile;
  }
  return outcome;
}

}  // namespace irl::experiments
