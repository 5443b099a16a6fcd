// One attempt of the patrol penetration task on the host: see irl/host/patrol.hpp.
#include "irl/host/patrol.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "irl/host/host_mdp.hpp"
#include "irl/host/thread_pool.hpp"
#include "irl/metrics/metrics.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/platform/clock.hpp"

namespace irl::host {

namespace {

constexpr std::int32_t kAgents = 2;
/// The equilibrium the patrollers play (section 7.1.2): (Sidestep, Stop).
constexpr std::int32_t kTrueProfile[kAgents] = {PatrolInteraction::kSidestep, PatrolInteraction::kStop};

/// Independent random streams of one seed: the patrollers' run, the observer, the learner.
constexpr std::uint64_t kStreamMission = 1;
constexpr std::uint64_t kStreamObserver = 2;
constexpr std::uint64_t kStreamLearner = 3;

std::uint64_t Stream(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (stream * 0x9E3779B97F4A7C15ULL);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ULL;
  x ^= x >> 29;
  return x;
}

void Check(Status status, const char* what) {
  if (status != Status::kOk) throw std::runtime_error(std::string(what) + ": " + StatusMessage(status));
}

}  // namespace

const PatrolMethodEntry* FindPatrolMethod(std::string_view name) {
  for (const PatrolMethodEntry& e : kPatrolMethods) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string PatrolMethodNames() {
  std::string names;
  for (const PatrolMethodEntry& e : kPatrolMethods) names += (names.empty() ? "" : ", ") + std::string(e.name);
  return names;
}

void ValidatePatrolOptions(const PatrolRunOptions& options) {
  if (options.map != "small") {
    throw std::invalid_argument("--map " + options.map.substr(0, 40) + ": the maps are: small");
  }
  const double step = 2.0;
  if (!(options.observe_seconds >= step) || !std::isfinite(options.observe_seconds)) {
    throw std::invalid_argument("--observe: at least one 2-second step of observation");
  }
  if (!(options.time_limit_seconds > 0.0) || !std::isfinite(options.time_limit_seconds) ||
      options.time_limit_seconds > 7200.0) {
    throw std::invalid_argument("--time-limit: at most 7200 seconds");
  }
  if (!(options.observe_seconds < options.time_limit_seconds)) {
    throw std::invalid_argument("--observe " + std::to_string(static_cast<long long>(options.observe_seconds)) +
                                ": the observation must end before the time limit (" +
                                std::to_string(static_cast<long long>(options.time_limit_seconds)) + " s)");
  }
  if (!(options.observability >= 0.0 && options.observability <= 1.0)) {
    throw std::invalid_argument("--observability: a fraction of the hallway in [0, 1]");
  }
  if (!(options.cpu_scale > 0.0) || !std::isfinite(options.cpu_scale)) {
    throw std::invalid_argument("--cpu-scale: a positive factor");
  }
  if (options.horizon < 1 || options.horizon > 1000 || options.rollouts < 1 || options.rollouts > 100000 ||
      options.warmup < 0 || options.threads < 1) {
    throw std::invalid_argument("--horizon in [1, 1000], --rollouts in [1, 100000]");
  }
}

PatrolRunResult RunPatrolAttempt(const PatrolRunOptions& options) {
  ValidatePatrolOptions(options);
  const double step = 2.0;
  const PatrolTaskMap& map = kPatrolSmallTask;
  const auto views = std::make_unique<PatrolViewTable>(map);
  const PatrolOptions patrol;
  auto mdp_storage = std::make_unique<PatrolMdp>();
  Check(BuildPatrolMdp(patrol, *mdp_storage), "building the patrol MDP");
  const MdpView mdp = mdp_storage->view();
  const std::vector<MdpView> mdps(kAgents, mdp);
  const PatrolInteraction game;
  const InteractionModel model = game.model(kAgents);

  // The patrollers' true policies: optimal for the true weights.
  std::vector<double> true_reward(mdp.sizes.rows());
  Check(ComputeReward(mdp, patrol.true_weights, true_reward), "the true reward");
  HostArena truth_memory(ValueIterationWorkspace::Bytes(kPatrolStates) + kAgents * SamplingWorkspace::Bytes(mdp.sizes) +
                         MetricsWorkspace::Bytes(kPatrolStates, kPatrolActions, PolicyEvaluationMethod::kDense));
  ValueIterationWorkspace vi;
  Check(vi.Create(truth_memory.arena(), kPatrolStates), "memory");
  std::vector<double> values(kPatrolStates);
  std::vector<std::int32_t> optimal(kPatrolStates);
  Check(SolveValueIteration(mdp, true_reward, {}, vi, values, optimal, nullptr), "the true policy");
  std::vector<double> true_policy(mdp.sizes.rows());
  Check(DeterministicToStochastic(mdp, optimal, true_policy), "the true policy");
  std::vector<SamplingWorkspace> truth(kAgents);
  for (SamplingWorkspace& s : truth) {
    Check(s.Create(truth_memory.arena(), mdp.sizes), "memory");
    Check(PrepareSampling(mdp, true_policy, {}, s), "the true policy");
  }
  MetricsWorkspace metrics;
  Check(metrics.Create(truth_memory.arena(), kPatrolStates, kPatrolActions, PolicyEvaluationMethod::kDense), "memory");

  // The mission: the patrollers' run up to the time limit.
  PatrolAttemptOptions attempt;
  attempt.step_seconds = step;
  attempt.observe_steps = static_cast<std::int32_t>(std::floor(options.observe_seconds / step));
  attempt.limit_steps = static_cast<std::int32_t>(std::floor(options.time_limit_seconds / step));
  attempt.horizon = options.horizon;
  attempt.rollouts = options.rollouts;
  attempt.cpu_scale = options.cpu_scale;
  attempt.random_start = options.method == PatrolMethod::kRandom;
  const std::size_t mission_steps = static_cast<std::size_t>(attempt.limit_steps) + 1;
  std::vector<std::int32_t> mission_states(kAgents * mission_steps), mission_actions(kAgents * mission_steps);
  const PatrolMissionView mission{kAgents, static_cast<std::int32_t>(mission_steps), mission_states, mission_actions};
  Rng mission_rng(Stream(options.seed, kStreamMission));
  const JointAgents true_agents{mdps, truth, std::span<const std::int32_t>(kTrueProfile, kAgents)};
  Check(SimulatePatrolMission(model, true_agents, options.warmup, mission_rng, mission), "simulating the patrol");

  // The learner.
  std::int32_t equilibria_count = 0;
  const Status counted = FindPureEquilibria(model.game, kAgents, {}, &equilibria_count);
  if (counted != Status::kCapacityExceeded) Check(counted, "the game's equilibria");
  std::vector<std::int32_t> equilibria(static_cast<std::size_t>(equilibria_count) * kAgents);
  Check(FindPureEquilibria(model.game, kAgents, equilibria, &equilibria_count), "the game's equilibria");
  ThreadPool pool(static_cast<std::size_t>(options.threads));
  PatrolRunResult result;
  const auto learn = [&](const TrajectoryStorage& observed, std::span<const std::uint8_t> visible, double budget,
                         PatrolLearned& learned) -> Status {
    if (options.method == PatrolMethod::kKnownPolicy) {
      for (std::int32_t i = 0; i < kAgents; ++i) {
        for (std::int32_t f = 0; f < kPatrolFeatures; ++f) {
          learned.weights[static_cast<std::size_t>(i * kPatrolFeatures + f)] = patrol.true_weights[static_cast<std::size_t>(f)];
        }
        learned.profile[static_cast<std::size_t>(i)] = kTrueProfile[i];
      }
      learned.interactions = true;
      return Status::kOk;
    }
    MirlStarOptions solver;
    solver.interaction = options.method == PatrolMethod::kMirlStar     ? InteractionHandling::kIgnore
                         : options.method == PatrolMethod::kMirlStarNe ? InteractionHandling::kKnownEquilibrium
                                                                       : InteractionHandling::kWeighted;
    std::vector<std::uint8_t> observed_states;
    for (std::int32_t i = 0; i < kAgents; ++i) observed_states.insert(observed_states.end(), visible.begin(), visible.end());
    solver.observed_states = observed_states;
    solver.equilibria = solver.interaction == InteractionHandling::kKnownEquilibrium
                            ? std::span<const std::int32_t>(kTrueProfile, kAgents)
                            : std::span<const std::int32_t>(equilibria);
    solver.seed = Stream(options.seed, kStreamLearner);
    if (options.threads > 1) solver.executor = pool.executor();
    if (!options.frozen_clock) solver.optimizer.deadline = platform::DeadlineAfterSeconds(budget);
    const std::vector<MdpSizes> sizes(kAgents, mdp.sizes);
    MirlStarCapacity capacity;
    capacity.agents = kAgents;
    capacity.equilibria = equilibria_count;
    capacity.trajectories = static_cast<std::size_t>(observed.size());
    capacity.steps = static_cast<std::size_t>(observed.total_steps());
    capacity.horizon = observed.size() > 0 ? static_cast<std::int32_t>(observed.Trajectory(0).size()) : 1;
    capacity.trace_rows = 0;
    HostArena memory(MirlStarWorkspace::Bytes(sizes, capacity));
    auto workspace = std::make_unique<MirlStarWorkspace>();
    IRL_RETURN_IF_ERROR(workspace->Create(memory.arena(), sizes, capacity));
    MirlStarSummary summary;
    const Status status = SolveMirlStar(model, mdps, observed, solver, *workspace, learned.weights, &summary);
    learned.interactions = solver.interaction != InteractionHandling::kIgnore;
    if (solver.interaction == InteractionHandling::kKnownEquilibrium) {
      for (std::int32_t i = 0; i < kAgents; ++i) learned.profile[static_cast<std::size_t>(i)] = kTrueProfile[i];
    } else if (solver.interaction == InteractionHandling::kWeighted && summary.equilibrium >= 0) {
      for (std::int32_t i = 0; i < kAgents; ++i) {
        learned.profile[static_cast<std::size_t>(i)] =
            equilibria[static_cast<std::size_t>(summary.equilibrium * kAgents + i)];
      }
      const auto count = static_cast<std::size_t>(equilibria_count);
      result.omega.assign(workspace->best_omega.begin(), workspace->best_omega.begin() + static_cast<std::ptrdiff_t>(count));
      if (options.equilibrium_mixture) {
        for (std::size_t k = 0; k < count * kAgents; ++k) learned.profiles[k] = equilibria[k];
        for (std::size_t e = 0; e < count; ++e) learned.omega[e] = workspace->best_omega[e];
        learned.equilibria = equilibria_count;
      }
    }
    return status;
  };
  const auto clock = [&]() -> double {
    return options.frozen_clock ? 0.0 : static_cast<double>(platform::NowNanoseconds()) * 1e-9;
  };

  HostArena observer_memory(PatrolObserverWorkspace::Bytes(mdp.sizes, kAgents, map, attempt.horizon, equilibria_count));
  PatrolObserverWorkspace workspace;
  Check(workspace.Create(observer_memory.arena(), mdp.sizes, kAgents, map, attempt.horizon, equilibria_count), "memory");
  HostTrajectories observed(kAgents, static_cast<std::size_t>(kAgents) * mission_steps);
  Rng observer_rng(Stream(options.seed, kStreamObserver));
  Check(RunPatrolAttempt(map, *views, model, mdps, mission, options.observability, attempt, learn, clock, observer_rng,
                         workspace, observed, result.outcome),
        "the attempt");

  result.learner_status = result.outcome.learner_status == Status::kOk ? "ok" : StatusMessage(result.outcome.learner_status);
  for (std::int32_t i = 0; i < observed.size(); ++i) {
    for (const Step& x : observed.Trajectory(i)) result.observed_steps += x.state_observed() ? 1 : 0;
  }
  for (std::int32_t k = 0; k < static_cast<std::int32_t>(std::lround(options.observability * kPatrolCells)); ++k) {
    result.visible_cells.push_back(map.view_order[static_cast<std::size_t>(k)]);
  }
  result.true_equilibrium.assign(kTrueProfile, kTrueProfile + kAgents);
  if (options.method != PatrolMethod::kRandom) {
    result.weights.assign(workspace.weights.begin(), workspace.weights.end());
    if (options.method != PatrolMethod::kMirlStar) result.equilibrium.assign(workspace.profile.begin(), workspace.profile.end());
    const std::size_t rows = mdp.sizes.rows();
    for (std::size_t i = 0; i < kAgents; ++i) {
      LearningMetrics m;
      Check(EvaluateLearnedPolicy(mdp, true_reward, std::span<const double>(workspace.stochastic).subspan(i * rows, rows),
                                  metrics, &m),
            "the learned behaviour accuracy");
      result.lba.push_back(m.lba);
    }
  }
  return result;
}

std::string PatrolResultJson(const PatrolRunOptions& options, const PatrolRunResult& result) {
  const auto round3 = [](double x) { return std::round(x * 1000.0) / 1000.0; };
  nlohmann::ordered_json j;
  std::string method;
  for (const PatrolMethodEntry& e : kPatrolMethods) {
    if (e.method == options.method) method = e.name;
  }
  const PatrolAttemptOutcome& o = result.outcome;
  j["map"] = options.map;
  j["method"] = method;
  j["seed"] = options.seed;
  j["observe_seconds"] = options.observe_seconds;
  j["observability"] = options.observability;
  j["goal_reached"] = o.goal_reached;
  j["detected"] = o.detected;
  j["timed_out"] = o.timed_out;
  j["mission_seconds"] = round3(o.mission_seconds);
  j["learning_seconds"] = round3(o.learning_seconds);
  j["planning_seconds"] = round3(o.planning_seconds);
  j["learning_mission_seconds"] = round3(o.learning_seconds * options.cpu_scale);
  j["cpu_scale"] = options.cpu_scale;
  j["plans"] = o.plans;
  j["start_step"] = o.start_step;
  j["end_step"] = o.end_step;
  double lba = 0.0;
  for (const double x : result.lba) lba += x / static_cast<double>(result.lba.size());
  j["lba"] = result.lba.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(lba);
  j["lba_per_patroller"] = result.lba;
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (std::int32_t i = 0; i < result.agents && !result.weights.empty(); ++i) {
    const auto begin = result.weights.begin() + i * result.features;
    weights.push_back(std::vector<double>(begin, begin + result.features));
  }
  j["weights"] = weights;
  j["equilibrium"] = result.equilibrium.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(result.equilibrium);
  j["omega"] = result.omega.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(result.omega);
  j["true_equilibrium"] = result.true_equilibrium;
  j["visible_cells"] = result.visible_cells;
  j["observed_steps"] = result.observed_steps;
  j["learner_status"] = result.learner_status;
  nlohmann::ordered_json path = nlohmann::ordered_json::array();
  for (std::int32_t k = 0; k < o.path_length; ++k) {
    const PatrolCell at = kPatrolSmallTask.at[static_cast<std::size_t>(o.observer_cells[k])];
    path.push_back({at.x, at.y});
  }
  j["path"] = path;
  return j.dump() + "\n";
}

}  // namespace irl::host
