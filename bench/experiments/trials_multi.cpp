// R10, R11, R12: interacting patrollers learned by mIRL*, mIRL*+ne and mIRL*+Int.
#include "trials_support.hpp"

#include "irl/host/thread_pool.hpp"

namespace irl::experiments {

namespace {

constexpr std::uint64_t kStreamStarts = 1;
constexpr std::uint64_t kStreamDemos = 2;
constexpr std::uint64_t kStreamLearner = 3;

/// Room for four patrollers' 180-step parts, a few joint trajectories each.
using JointDemonstrations = FixedTrajectories<64, 64 * 400>;

/// The cells the observer sees: the `count` nearest the centre cell along the hallway.
std::vector<std::uint8_t> VisibleStates(int count) {
  std::vector<std::uint8_t> visible(static_cast<std::size_t>(kPatrolStates), 0);
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    const std::int32_t d = c > kPatrolCentreCell ? c - kPatrolCentreCell : kPatrolCentreCell - c;
    // Cells at distance d come in pairs (one each side) except the centre; keep the nearest.
    const int rank = d == 0 ? 0 : 2 * d - (c < kPatrolCentreCell ? 1 : 0);
    if (rank >= count) continue;
    for (std::int32_t h = 0; h < kPatrolHeadings; ++h) visible[static_cast<std::size_t>(c * kPatrolHeadings + h)] = 1;
  }
  return visible;
}

}  // namespace

MultiPatrolOutcome RunMultiPatrolTrial(const MultiPatrolTrial& setup, std::uint64_t seed) {
  MultiPatrolOutcome out;
#define TRY(expr)                  \
  do {                             \
    const Status status_ = (expr); \
    if (status_ != Status::kOk) {  \
      out.status = status_;        \
      return out;                  \
    }                              \
  } while (false)
  const int n = setup.agents;
  const auto width = static_cast<std::size_t>(n);
  if (n < 2 || n > kMaxAgents || setup.trajectories < 1 || setup.length < 2) { out.status = Status::kInvalidArgument; return out; }
  const PatrolOptions options;
  auto mdp_storage = std::make_unique<PatrolMdp>();
  TRY(BuildPatrolMdp(options, *mdp_storage));
  const MdpView mdp = mdp_storage->view();
  const std::vector<MdpView> mdps(width, mdp);
  const PatrolInteraction game;
  const InteractionModel model = game.model(n);

  std::int32_t count = 0;
  const Status counted = FindPureEquilibria(model.game, n, {}, &count);
  if (counted != Status::kOk && counted != Status::kCapacityExceeded) { out.status = counted; return out; }
  if (count < 1) { out.status = Status::kInvalidArgument; return out; }
  std::vector<std::int32_t> equilibria(static_cast<std::size_t>(count) * width);
  TRY(FindPureEquilibria(model.game, n, equilibria, &count));
  out.equilibria = count;
  const std::size_t truth = static_cast<std::size_t>(setup.equilibrium) % static_cast<std::size_t>(count);
  const std::span<const std::int32_t> profile = std::span<const std::int32_t>(equilibria).subspan(truth * width, width);

  // The experts: the optimal policy of the true weights, each from its own random start.
  std::vector<double> reward(mdp.sizes.rows()), values(static_cast<std::size_t>(kPatrolStates));
  std::vector<std::int32_t> optimal(static_cast<std::size_t>(kPatrolStates));
  Memory memory(ValueIterationWorkspace::Bytes(kPatrolStates) + width * SamplingWorkspace::Bytes(mdp.sizes) +
                MetricsWorkspace::Bytes(kPatrolStates, kPatrolActions, PolicyEvaluationMethod::kDense));
  ValueIterationWorkspace vi;
  TRY(vi.Create(memory.arena(), kPatrolStates));
  TRY(ComputeReward(mdp, options.true_weights, reward));
  TRY(SolveValueIteration(mdp, reward, {}, vi, values, optimal, nullptr));
  std::vector<double> stochastic(mdp.sizes.rows());
  TRY(DeterministicToStochastic(mdp, optimal, stochastic));
  std::vector<SamplingWorkspace> samplers(width);
  for (SamplingWorkspace& s : samplers) {
    TRY(s.Create(memory.arena(), mdp.sizes));
    TRY(PrepareSampling(mdp, stochastic, {}, s));
  }
  const JointAgents agents{mdps, samplers, profile};
  auto demos = std::make_unique<JointDemonstrations>();
  Rng rng(SeedStream(seed, kStreamDemos));
  std::vector<Step> scratch(width * static_cast<std::size_t>(setup.length));
  TRY(
      SampleJointTrajectories(model, agents, setup.trajectories, setup.length, rng, scratch, *demos));
  (void)kStreamStarts;
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(demos->total_steps()));
  TRY(MarkObservedInteractions(model, *demos, flags));
  for (const std::uint8_t f : flags) out.interacting_steps += f;

  // Occlusion.
  out.visible_cells = static_cast<int>(std::lround(setup.observability * kPatrolCells));
  const std::vector<std::uint8_t> visible = VisibleStates(out.visible_cells);
  std::vector<std::uint8_t> hidden(visible.size());
  for (std::size_t s = 0; s < visible.size(); ++s) hidden[s] = visible[s] != 0 ? 0 : 1;
  TRY(OccludeStates(hidden, *demos));
  TRY(MarkObservedInteractions(model, *demos, flags));
  for (const std::uint8_t f : flags) out.observed_interacting += f;
  std::vector<std::uint8_t> observed;
  for (std::size_t i = 0; i < width; ++i) observed.insert(observed.end(), visible.begin(), visible.end());

  MetricsWorkspace metrics;
  TRY(metrics.Create(memory.arena(), kPatrolStates, kPatrolActions, PolicyEvaluationMethod::kDense));
  const std::vector<MdpSizes> sizes(width, mdp.sizes);
  MirlStarCapacity capacity;
  capacity.agents = n;
  capacity.equilibria = count;
  capacity.trajectories = static_cast<std::size_t>(demos->size());
  capacity.steps = static_cast<std::size_t>(demos->total_steps());
  capacity.horizon = setup.length;
  capacity.trace_rows = setup.max_iterations > 0 ? setup.max_iterations : 4000;
  Memory learner_memory(MirlStarWorkspace::Bytes(sizes, capacity));
  auto workspace = std::make_unique<MirlStarWorkspace>();
  TRY(workspace->Create(learner_memory.arena(), sizes, capacity));
  host::ThreadPool pool(static_cast<std::size_t>(setup.threads > 1 ? setup.threads : 1));

  const auto run = [&](InteractionHandling handling, MultiPatrolMethod& result) {
    MirlStarOptions o;
    o.interaction = handling;
    o.optimizer.max_iterations = setup.max_iterations;
    o.rollouts = setup.rollouts;
    o.seed = SeedStream(seed, kStreamLearner);
    o.observed_states = observed;
    o.equilibria = handling == InteractionHandling::kKnownEquilibrium ? profile : std::span<const std::int32_t>(equilibria);
    if (setup.threads > 1) o.executor = pool.executor();
    std::vector<double> weights(width * static_cast<std::size_t>(kPatrolFeatures), 0.0);
    MirlStarSummary summary;
    const Stopwatch watch;
    result.status = SolveMirlStar(model, mdps, *demos, o, *workspace, weights, &summary);
    result.seconds = watch.Seconds();
    if (result.status != Status::kOk) return;
    result.iterations = summary.optimizer.iterations;
    result.evaluations = summary.optimizer.evaluations;
    double lba = 0.0;
    for (std::size_t i = 0; i < width; ++i) {
      LearningMetrics m;
      result.status = EvaluateLearnedPolicy(mdp, reward, workspace->policy(i), metrics, &m);
      if (result.status != Status::kOk) return;
      lba += m.lba / static_cast<double>(width);
    }
    result.lba = lba;
    if (handling == InteractionHandling::kWeighted) {
      result.equilibrium = summary.equilibrium;
      result.omega_true = workspace->best_omega[truth];
      result.entropy.assign(workspace->entropy_trace.begin(), workspace->entropy_trace.begin() + summary.trace_rows);
    }
  };
  if (setup.run_plain) run(InteractionHandling::kIgnore, out.plain);
  if (setup.run_known) run(InteractionHandling::kKnownEquilibrium, out.known);
  if (setup.run_int) run(InteractionHandling::kWeighted, out.weighted);
  return out;
#undef TRY
}

}  // namespace irl::experiments
