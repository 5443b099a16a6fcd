// One attempt of the patrol penetration task on the host: see irl/host/patrol.hpp.
#include "irl/host/patrol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "irl/domains/patrol_dynamics.hpp"
#include "irl/dynamics/dbn_em.hpp"
#include "irl/dynamics/error_models.hpp"
#include "irl/dynamics/exact_feature_solver.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/host/png.hpp"
#include "irl/host/thread_pool.hpp"
#include "irl/metrics/metrics.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/multi/multi_hidden_data_em.hpp"
#include "irl/platform/clock.hpp"

namespace irl::host {

namespace {

constexpr std::int32_t kAgents = 2;
/// The equilibrium the patrollers play (section 7.1.2): (Sidestep, Stop).
constexpr std::int32_t kTrueProfile[kAgents] = {PatrolInteraction::kSidestep, PatrolInteraction::kStop};

void Check(Status status, const char* what) {
  if (status != Status::kOk) throw std::runtime_error(std::string(what) + ": " + StatusMessage(status));
}

/// A patroller's true transition function from its transition features' success
/// probabilities (left wheel, right wheel, navigation, floor; Eq. 5.1 with the Stop error model
/// of section 7.3), into `out` (2 outcomes per state-action).
Status BuildWheelMdp(const MdpView& base, std::span<const double> probabilities, MdpStorage& out) {
  auto table = std::make_unique<TransitionFeatures<kPatrolStates, kPatrolActions>>();
  IRL_RETURN_IF_ERROR(BuildPatrolTransitionModel(*table));
  std::vector<double> xy(2 * static_cast<std::size_t>(kPatrolStates));
  IRL_RETURN_IF_ERROR(PatrolStatePositions(PatrolOptions{}, xy));
  return BuildTransitionFunction(base, *table, probabilities, ErrorModel::kStop, StatePositions{xy, kPatrolNearbyRadius},
                                 base.max_successors(), out);
}

/// A transition function learned from what the observer saw (LearnPatrolDynamics, the firmware
/// program's learner), into `out`; `base` gives the map's structure, features, start and
/// discount. `out` has `successors` outcomes per state-action: an error model that needs more
/// (Nearby States and Uniform, on this map) gives way to the most likely one that fits.
Status LearnObservedTransitions(const TrajectoryStorage& observed, const MdpView& base, MdpStorage& out,
                                std::int32_t successors, const PatrolDynamicsOptions& options,
                                std::vector<double>& probabilities, std::string& error_model) {
  auto table = std::make_unique<TransitionFeatures<kPatrolStates, kPatrolActions>>();
  IRL_RETURN_IF_ERROR(BuildPatrolTransitionModel(*table));
  // The differential-drive mapping pools every transition into one of at most 4 feature sets.
  constexpr std::int32_t kConstraints = kPatrolActions;
  std::array<FeatureConstraint, kConstraints> constraints{};
  HostArena memory(PatrolDynamicsBytes(kConstraints));
  std::vector<double> xy(2 * static_cast<std::size_t>(kPatrolStates));
  probabilities.resize(static_cast<std::size_t>(kPatrolTransitionFeatures));  // LearnPatrolDynamics fills it
  PatrolDynamicsEstimate estimate;
  IRL_RETURN_IF_ERROR(
      LearnPatrolDynamics(*table, observed, constraints, memory.arena(), xy, probabilities, &estimate, options));
  const StatePositions positions{xy, kPatrolNearbyRadius};
  const ErrorModelSelection& selection = estimate.error_model;
  // The models by likelihood, ties in ChooseErrorModel's order (Stop first).
  std::array<int, kErrorModelCount> order{};
  for (int m = 0; m < kErrorModelCount; ++m) order[static_cast<std::size_t>(m)] = m;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return selection.log_likelihood[a] > selection.log_likelihood[b]; });
  Status built = Status::kCapacityExceeded;
  for (const int m : order) {
    if (!selection.available[m]) continue;
    built = BuildTransitionFunction(base, *table, probabilities, static_cast<ErrorModel>(m), positions, successors, out);
    if (built == Status::kCapacityExceeded) continue;
    IRL_RETURN_IF_ERROR(built);
    error_model = ErrorModelName(static_cast<ErrorModel>(m));
    break;
  }
  return built;
}

/// mirl-star-t-int's and known-r-t's models, one per patroller (`agents` of them): each learned from that
/// patroller's observed steps into models[i], or with `shared` one learned from both patrollers'
/// steps (as the firmware program does) into models[0], which every patroller then uses. The
/// learned probabilities and error models go to `result`, one entry per patroller.
Status LearnPatrollersTransitions(const TrajectoryStorage& observed, const MdpView& base,
                                  std::span<const std::unique_ptr<HostMdp>> models, std::int32_t agents,
                                  std::int32_t successors, bool shared, const PatrolDynamicsOptions& options,
                                  PatrolRunResult& result) {
  const auto width = static_cast<std::size_t>(agents);
  result.feature_probabilities.assign(width, {});
  result.error_model.assign(width, {});
  if (shared) {
    IRL_RETURN_IF_ERROR(LearnObservedTransitions(observed, base, *models[0], successors, options,
                                                 result.feature_probabilities[0], result.error_model[0]));
    for (std::size_t i = 1; i < width; ++i) {
      result.feature_probabilities[i] = result.feature_probabilities[0];
      result.error_model[i] = result.error_model[0];
    }
    return Status::kOk;
  }
  HostTrajectories part(static_cast<std::size_t>(std::max<std::int32_t>(1, observed.size())),
                        static_cast<std::size_t>(std::max<std::int32_t>(1, observed.total_steps())));
  for (std::size_t i = 0; i < width; ++i) {
    IRL_RETURN_IF_ERROR(CopyAgentTrajectories(observed, static_cast<std::int32_t>(i), part));
    IRL_RETURN_IF_ERROR(LearnObservedTransitions(part, base, *models[i], successors, options,
                                                 result.feature_probabilities[i], result.error_model[i]));
  }
  return Status::kOk;
}

/// dbn-em's candidate outcomes, into `out`, each with the same probability: with `all_states`
/// every state-action of the map `base` may lead to any state (a full table, as the
/// dissertation's DBN has), else to the states one of the map's actions leads to from its state
/// (the cells ahead, the turns and staying put: DBN_EM is then told which states neighbour
/// which, as the transition features are, but not which action goes where nor how often it fails).
Status BuildDbnCandidates(const MdpView& base, bool all_states, std::int32_t successors, MdpStorage& out) {
  MdpSizes sizes = base.sizes;
  sizes.successors = successors;
  IRL_RETURN_IF_ERROR(out.Reset(sizes, base.discount));
  IRL_RETURN_IF_ERROR(out.SetInitial(base.initial.first(static_cast<std::size_t>(base.num_states()))));
  std::vector<std::int32_t> near;
  for (std::int32_t s = 0; s < base.num_states(); ++s) {
    near.clear();
    if (all_states) {
      for (std::int32_t x = 0; x < base.num_states(); ++x) near.push_back(x);
    } else {
      for (std::int32_t a = 0; a < base.num_actions(); ++a) {
        for (int k = 0; k < base.SuccessorCount(s, a); ++k) {
          const std::int32_t next = base.Next(s, a, k);
          if (std::find(near.begin(), near.end(), next) == near.end()) near.push_back(next);
        }
      }
    }
    for (std::int32_t a = 0; a < base.num_actions(); ++a) {
      for (std::int32_t f = 0; f < base.num_features(); ++f) IRL_RETURN_IF_ERROR(out.SetFeature(s, a, f, base.Feature(s, a, f)));
      if (!base.HasTransitions(s, a)) continue;
      for (const std::int32_t next : near) {
        const Status added = out.AddTransition(s, a, next, 1.0 / static_cast<double>(near.size()));
        if (added == Status::kTooManySuccessors) return Status::kCapacityExceeded;
        IRL_RETURN_IF_ERROR(added);
      }
    }
  }
  return Status::kOk;
}

/// dbn-em's models: each patroller's table learned by DBN_EM (LearnTransitionsDbnEm) from that
/// patroller's observed steps over `candidates`, hidden steps confined to the states the
/// observer does not see (`hidden`, S flags), into models[i]; a row that gets no expected
/// count keeps its uniform start. The iterations, likelihoods and rows seen go to `result`.
Status LearnPatrollersTransitionsDbnEm(const TrajectoryStorage& observed, const MdpView& candidates,
                                       std::span<const std::uint8_t> hidden,
                                       std::span<const std::unique_ptr<HostMdp>> models, std::int32_t agents,
                                       const Deadline& deadline, PatrolRunResult& result) {
  const auto width = static_cast<std::size_t>(agents);
  result.dbn_em_iterations.assign(width, 0);
  result.dbn_em_log_likelihood.assign(width, 0.0);
  result.dbn_em_rows_seen.assign(width, 0);
  HostTrajectories part(static_cast<std::size_t>(std::max<std::int32_t>(1, observed.size())),
                        static_cast<std::size_t>(std::max<std::int32_t>(1, observed.total_steps())));
  std::int32_t longest = 1;
  for (std::int32_t j = 0; j < observed.size(); ++j) {
    longest = std::max(longest, static_cast<std::int32_t>(observed.Trajectory(j).size()));
  }
  HostArena memory(DbnEmWorkspace::Bytes(candidates.sizes, longest));
  DbnEmWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), candidates.sizes, longest));
  std::vector<double> probability(candidates.sizes.slots());
  std::vector<std::uint8_t> seen(candidates.sizes.rows());
  DbnEmOptions options;
  options.deadline = deadline;
  for (std::size_t i = 0; i < width; ++i) {
    IRL_RETURN_IF_ERROR(CopyAgentTrajectories(observed, static_cast<std::int32_t>(i), part));
    DbnEmSummary summary;
    IRL_RETURN_IF_ERROR(
        LearnTransitionsDbnEm(candidates, part, {}, hidden, options, workspace, probability, &summary));
    IRL_RETURN_IF_ERROR(CopyMdpWithProbabilities(candidates, probability, *models[i]));
    std::fill(seen.begin(), seen.end(), std::uint8_t{0});
    for (std::int32_t j = 0; j < part.size(); ++j) {
      const std::span<const Step> steps = part.Trajectory(j);
      for (std::size_t t = 0; t + 1 < steps.size(); ++t) {
        if (steps[t].state_observed() && steps[t].action_observed() && steps[t + 1].state_observed()) {
          seen[candidates.Row(steps[t].state, steps[t].action)] = 1;
        }
      }
    }
    result.dbn_em_iterations[i] = summary.iterations;
    result.dbn_em_log_likelihood[i] = summary.log_likelihood;
    result.dbn_em_rows_seen[i] = static_cast<std::int32_t>(std::count(seen.begin(), seen.end(), std::uint8_t{1}));
  }
  return Status::kOk;
}

/// Multi-agent Hidden Data EM as section 7.2 runs it on the patrol: no restarts, at most 7 EM
/// iterations (3 with three-step blocks), 50 kept sweeps per E-step; the hidden states are where
/// the observer does not see. With kMhdemInt the equilibrium is learned among `equilibria`.
Status LearnByHiddenDataEm(const PatrolRunOptions& options, const InteractionModel& model,
                           std::span<const MdpView> mdps, const TrajectoryStorage& observed,
                           std::span<const std::uint8_t> visible, const std::vector<std::int32_t>& equilibria,
                           std::int32_t equilibria_count, double budget, ThreadPool& pool, PatrolLearned& learned,
                           PatrolRunResult& result) {
  const auto width = static_cast<std::size_t>(kAgents);
  const bool learn_equilibrium = options.method == PatrolMethod::kMhdemInt;
  MultiHiddenDataEmOptions solver;
  solver.e_step = JointEStep::kGibbs;
  solver.gibbs.sampler = options.method == PatrolMethod::kHdemGibbs       ? JointSampler::kGibbs
                         : options.method == PatrolMethod::kHdemMaBlocked ? JointSampler::kAgentsBlocked
                         : options.method == PatrolMethod::kHdemBlocked3  ? JointSampler::kMultiStepBlocked
                                                                          : JointSampler::kBlocked;
  solver.gibbs.seed = PatrolStreamSeed(options.seed, kPatrolStreamLearner);
  solver.max_iterations = options.method == PatrolMethod::kHdemBlocked3 ? kPatrolHiddenDataEmMultiStepIterations
                                                                         : kPatrolHiddenDataEmIterations;
  solver.m_step.l2 = options.l2;
  if (learn_equilibrium) {
    solver.equilibria = equilibria;
  } else {
    solver.equilibrium = std::span<const std::int32_t>(kTrueProfile, kAgents);
  }
  std::vector<std::uint8_t> candidates;
  for (std::size_t i = 0; i < width; ++i) {
    for (const std::uint8_t v : visible) candidates.push_back(v != 0 ? 0 : 1);
  }
  solver.hidden_candidates = candidates;
  if (options.threads > 1) solver.executor = pool.executor();
  if (!options.frozen_clock) solver.deadline = platform::DeadlineAfterSeconds(budget);
  const std::vector<MdpSizes> sizes(width, mdps[0].sizes);
  MultiHiddenDataEmCapacity capacity;
  capacity.agents = kAgents;
  capacity.joint_trajectories = static_cast<std::size_t>(observed.size()) / width;
  capacity.equilibria = learn_equilibrium ? equilibria_count : 1;
  capacity.horizon = observed.size() > 0 ? static_cast<int>(observed.Trajectory(0).size()) : 1;
  // The largest block: the hidden state-actions of one step, of two agents at a step, or of
  // three steps; capped as `irl learn` caps it (a larger block is refused as the E-step meets it).
  double hidden_rows = 0.0;
  for (const std::uint8_t v : visible) hidden_rows += v != 0 ? 0.0 : static_cast<double>(kPatrolActions);
  double block = std::max(hidden_rows, static_cast<double>(kPatrolActions));
  if (solver.gibbs.sampler == JointSampler::kAgentsBlocked) block = block * block;
  if (solver.gibbs.sampler == JointSampler::kMultiStepBlocked) block = block * block * block;
  capacity.block_candidates = std::max<std::size_t>(static_cast<std::size_t>(std::min(block, 4.0e6)),
                                                    static_cast<std::size_t>(capacity.equilibria));
  HostArena memory(MultiHiddenDataEmWorkspace::Bytes(sizes, capacity));
  auto workspace = std::make_unique<MultiHiddenDataEmWorkspace>();
  IRL_RETURN_IF_ERROR(workspace->Create(memory.arena(), sizes, capacity));
  MultiHiddenDataEmSummary summary;
  const Status status = SolveMultiHiddenDataEm(model, mdps, observed, solver, *workspace, learned.weights, &summary);
  learned.interactions = true;
  if (learn_equilibrium && summary.equilibrium >= 0) {
    for (std::size_t i = 0; i < width; ++i) {
      learned.profile[i] = equilibria[static_cast<std::size_t>(summary.equilibrium) * width + i];
    }
    const auto count = static_cast<std::size_t>(equilibria_count);
    result.omega.assign(workspace->posterior.begin(), workspace->posterior.begin() + static_cast<std::ptrdiff_t>(count));
  } else {
    for (std::size_t i = 0; i < width; ++i) learned.profile[i] = kTrueProfile[i];
  }
  return status;
}

/// The picture of an attempt: the map (walls dark, the hallway grey, the cells the observer sees
/// light blue, rooms cream, its start green, its goal gold), the last forecast as a red tint (the
/// share of projections and steps in which a patroller sees the cell), each patroller's visits
/// during the mission as dots (blue for the first, purple for the second, larger for more
/// visits) and the observer's walk as a red line.
void DrawPatrolPicture(const std::string& path, const PatrolTaskMap& map, const PatrolMissionView& mission,
                       const PatrolObserverWorkspace& w, std::int32_t rollouts, std::int32_t horizon,
                       const PatrolAttemptOutcome& o) {
  constexpr int kCell = 28;
  int min_x = 1000, max_x = -1000, min_y = 1000, max_y = -1000;
  for (std::int32_t c = 0; c < map.cells; ++c) {
    const PatrolCell p = map.at[static_cast<std::size_t>(c)];
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  --min_x, ++max_x, --min_y, ++max_y;  // a wall all round
  RgbImage image((max_x - min_x + 1) * kCell, (max_y - min_y + 1) * kCell, Rgb{60, 60, 60});
  const auto left = [&](PatrolCell p) { return (p.x - min_x) * kCell; };
  const auto top = [&](PatrolCell p) { return (max_y - p.y) * kCell; };
  const auto cells = static_cast<std::size_t>(map.cells);
  std::vector<double> seen(cells, 0.0);
  if (rollouts > 0 && w.seen.size() == static_cast<std::size_t>(horizon + 1) * cells) {
    for (std::size_t k = 0; k <= static_cast<std::size_t>(horizon); ++k) {
      for (std::size_t c = 0; c < cells; ++c) seen[c] += static_cast<double>(w.seen[k * cells + c]);
    }
    for (double& s : seen) s /= static_cast<double>(rollouts) * static_cast<double>(horizon + 1);
  }
  for (std::int32_t c = 0; c < map.cells; ++c) {
    const PatrolCell p = map.at[static_cast<std::size_t>(c)];
    const std::int32_t hall = map.hallway[static_cast<std::size_t>(c)];
    Rgb colour{250, 245, 230};
    if (c == map.start) colour = Rgb{150, 220, 150};
    if (c == map.goal) colour = Rgb{250, 210, 80};
    if (hall != kHidden) {
      const bool visible = w.visible[static_cast<std::size_t>(hall * kPatrolHeadings)] != 0;
      colour = visible ? Rgb{200, 225, 250} : Rgb{215, 215, 215};
    }
    const double a = std::min(1.0, 1.5 * seen[static_cast<std::size_t>(c)]) * 0.7;
    const auto blend = [a](std::uint8_t x, double to) { return static_cast<std::uint8_t>(x * (1.0 - a) + to * a); };
    colour = Rgb{blend(colour.r, 230.0), blend(colour.g, 40.0), blend(colour.b, 40.0)};
    image.Fill(left(p) + 1, top(p) + 1, left(p) + kCell - 1, top(p) + kCell - 1, colour);
  }
  const Rgb patroller_colour[2] = {Rgb{40, 80, 200}, Rgb{150, 50, 160}};
  const std::int32_t end = o.end_step >= 0 && o.end_step < mission.steps ? o.end_step + 1 : mission.steps;
  for (std::int32_t i = 0; i < mission.agents && i < 2; ++i) {
    std::vector<int> visits(cells, 0);
    for (std::int32_t t = 0; t < end; ++t) ++visits[static_cast<std::size_t>(map.of_hallway[static_cast<std::size_t>(PatrolCellOf(mission.State(i, t)))])];
    const int most = std::max(1, *std::max_element(visits.begin(), visits.end()));
    for (std::size_t c = 0; c < cells; ++c) {
      if (visits[c] == 0) continue;
      const PatrolCell p = map.at[c];
      const int r = 2 + static_cast<int>(5.0 * std::sqrt(static_cast<double>(visits[c]) / most));
      const int cx = left(p) + (i == 0 ? kCell / 3 : 2 * kCell / 3);
      const int cy = top(p) + (i == 0 ? kCell / 3 : 2 * kCell / 3);
      image.Fill(cx - r / 2, cy - r / 2, cx + (r + 1) / 2, cy + (r + 1) / 2, patroller_colour[i]);
    }
  }
  PatrolCell at = map.at[static_cast<std::size_t>(map.start)];
  for (std::int32_t k = 0; k < o.path_length; ++k) {
    const PatrolCell next = map.at[static_cast<std::size_t>(o.observer_cells[k])];
    image.Line(left(at) + kCell / 2, top(at) + kCell / 2, left(next) + kCell / 2, top(next) + kCell / 2, 3,
               Rgb{220, 30, 30});
    at = next;
  }
  if (o.detected) image.Fill(left(at) + 6, top(at) + 6, left(at) + kCell - 6, top(at) + kCell - 6, Rgb{0, 0, 0});
  if (!WritePng(path, image)) throw std::invalid_argument("--picture " + path + ": cannot be written");
}

}  // namespace

const PatrolMethodEntry* FindPatrolMethod(std::string_view name) {
  for (const PatrolMethodEntry& e : kPatrolMethods) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

double PatrolAssumedSuccess(PatrolMethod method) {
  switch (method) {
    case PatrolMethod::kFixedT70:
    case PatrolMethod::kKnownR70: return 0.70;
    case PatrolMethod::kFixedT80:
    case PatrolMethod::kKnownR80: return 0.80;
    case PatrolMethod::kFixedT90:
    case PatrolMethod::kKnownR90: return 0.90;
    case PatrolMethod::kFixedT95:
    case PatrolMethod::kKnownR95: return 0.95;
    default: return PatrolOptions{}.success_probability;
  }
}

double PatrolCpuScale(std::string_view name, PatrolMethod method) {
  for (const PatrolCpuTarget& t : kPatrolCpuTargets) {
    if (t.name == name) return PatrolUsesHiddenDataEm(method) ? t.hidden_data_em : t.mirl_star;
  }
  return 0.0;
}

std::string PatrolCpuTargetNames() {
  std::string names;
  for (const PatrolCpuTarget& t : kPatrolCpuTargets) names += (names.empty() ? "" : ", ") + std::string(t.name);
  return names;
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
  if (!(options.l2 >= 0.0) || !std::isfinite(options.l2)) throw std::invalid_argument("--l2: a precision >= 0");
  if (options.search_iterations < 0) throw std::invalid_argument("--search-iterations: 0 or more");
  if (!(options.damaged_left_wheel >= 0.0 && options.damaged_left_wheel <= 1.0)) {
    throw std::invalid_argument("--damaged-wheel " + std::to_string(options.damaged_left_wheel) +
                                ": 0 (no damage) or a success probability in (0, 1]");
  }
  if (!(options.transition_prior >= 0.0) || !std::isfinite(options.transition_prior)) {
    throw std::invalid_argument("--transition-prior: a pseudo-count >= 0");
  }
  if (options.shared_transitions && options.method != PatrolMethod::kMirlStarTInt &&
      options.method != PatrolMethod::kKnownRT) {
    throw std::invalid_argument(
        "--shared-transitions: only mirl-star-t-int and known-r-t learn the transition features");
  }
  if (!(options.cpu_scale > 0.0) || !std::isfinite(options.cpu_scale)) {
    throw std::invalid_argument("--cpu-scale: a positive factor");
  }
  if (std::floor(options.observe_seconds / step) >= std::floor(options.time_limit_seconds / step)) {
    throw std::invalid_argument("--observe " + std::to_string(static_cast<long long>(options.observe_seconds)) +
                                ": the observation must end at least one 2-second step before the time limit (" +
                                std::to_string(static_cast<long long>(options.time_limit_seconds)) + " s)");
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
  // The patrollers' true transition functions: the map's 92.5 %, or with a damaged wheel both
  // built from transition features (PatrolRunOptions::damaged_left_wheel), the second
  // patroller's left wheel the damaged one.
  std::vector<std::unique_ptr<HostMdp>> wheel_storage;
  std::vector<MdpView> mdps(kAgents, mdp);
  if (options.damaged_left_wheel > 0.0) {
    for (std::int32_t i = 0; i < kAgents; ++i) {
      std::vector<double> p = {kPatrolSoundWheel, kPatrolSoundWheel, kPatrolSoundWheel, kPatrolSoundFloor};
      if (i == 1) p[static_cast<std::size_t>(PatrolTransitionFeature::kLeftWheel)] = options.damaged_left_wheel;
      wheel_storage.push_back(std::make_unique<HostMdp>(mdp.sizes, mdp.discount));
      Check(BuildWheelMdp(mdp, p, *wheel_storage.back()), "building a patroller's transition function");
      mdps[static_cast<std::size_t>(i)] = wheel_storage.back()->view();
    }
  }
  // The observer's model of the patrollers: their MDP, or under a fixed-T method (fixed-t-*,
  // known-r-70 to -95) the same map with the success rate it assumes; it learns and predicts
  // with it.
  PatrolOptions assumed = patrol;
  assumed.success_probability = PatrolAssumedSuccess(options.method);
  auto model_storage = std::make_unique<PatrolMdp>();
  Check(BuildPatrolMdp(assumed, *model_storage), "building the observer's model of the patrollers");
  // mirl-star-t-int, known-r-t and dbn-em learn their model at each decision, with room for
  // the intended outcome and those of the other actions: every solver sweeps every outcome slot
  // of a row, so room for Uniform's 124 would cost 25 times these 5 (and these 5 already 2.5
  // times the known T's 2). dbn-em's full table takes those 124 (--dbn-candidates all). Before
  // the first decision the transition features' model is what no observation gives, moves that
  // always succeed; DBN_EM's is its uniform start.
  const bool learns_t = PatrolLearnsTransitions(options.method);
  const bool dbn_em = options.method == PatrolMethod::kDbnEm;
  const bool full_table = dbn_em && options.dbn_candidates == PatrolDbnCandidates::kAllStates;
  const std::int32_t learned_successors = full_table ? kPatrolStates : 1 + kPatrolActions;
  MdpSizes learned_sizes = mdp.sizes;
  learned_sizes.successors = learned_successors;
  // One learned model per patroller, or one for both with --shared-transitions.
  std::vector<std::unique_ptr<HostMdp>> learned_t;
  for (std::int32_t i = 0; learns_t && i < (options.shared_transitions ? 1 : kAgents); ++i) {
    learned_t.push_back(std::make_unique<HostMdp>(learned_sizes, mdp.discount));
  }
  std::unique_ptr<HostMdp> candidates;
  const PatrolDynamicsOptions dynamics = options.transition_prior > 0.0
                                             ? PatrolDynamicsOptions{options.transition_prior, true}
                                             : PatrolDynamicsOptions::AsSeen();
  PatrolRunResult result;
  if (dbn_em) {
    candidates = std::make_unique<HostMdp>(learned_sizes, mdp.discount);
    Check(BuildDbnCandidates(mdp, full_table, learned_successors, *candidates), "dbn-em's candidate outcomes");
    for (const std::unique_ptr<HostMdp>& m : learned_t) {
      Check(CopyMdpWithProbabilities(candidates->view(), candidates->view().probability, *m), "the observer's model");
    }
  } else if (learns_t) {
    const HostTrajectories nothing(kAgents, 1);
    Check(LearnPatrollersTransitions(nothing, mdp, learned_t, kAgents, learned_successors, options.shared_transitions,
                                     dynamics, result),
          "the observer's model");
  }
  // Known Policy knows the true transition functions too.
  std::vector<MdpView> model_mdps(kAgents, model_storage->view());
  for (std::size_t i = 0; i < model_mdps.size(); ++i) {
    if (learns_t) model_mdps[i] = learned_t[std::min(i, learned_t.size() - 1)]->view();
    if (options.method == PatrolMethod::kKnownPolicy) model_mdps[i] = mdps[i];
  }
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
  std::vector<double> true_policy(mdp.sizes.rows());
  std::vector<SamplingWorkspace> truth(kAgents);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    Check(SolveValueIteration(mdps[i], true_reward, {}, vi, values, optimal, nullptr), "the true policy");
    Check(DeterministicToStochastic(mdps[i], optimal, true_policy), "the true policy");
    Check(truth[i].Create(truth_memory.arena(), mdp.sizes), "memory");
    Check(PrepareSampling(mdps[i], true_policy, {}, truth[i]), "the true policy");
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
  attempt.start_rule = options.start_rule;
  const std::size_t mission_steps = static_cast<std::size_t>(attempt.limit_steps) + 1;
  std::vector<std::int32_t> mission_states(kAgents * mission_steps), mission_actions(kAgents * mission_steps);
  const PatrolMissionView mission{kAgents, static_cast<std::int32_t>(mission_steps), mission_states, mission_actions};
  Rng mission_rng(PatrolStreamSeed(options.seed, kPatrolStreamMission));
  const JointAgents true_agents{mdps, truth, std::span<const std::int32_t>(kTrueProfile, kAgents)};
  Check(SimulatePatrolMission(model, true_agents, options.warmup, mission_rng, mission), "simulating the patrol");

  // The learner.
  std::int32_t equilibria_count = 0;
  const Status counted = FindPureEquilibria(model.game, kAgents, {}, &equilibria_count);
  if (counted != Status::kCapacityExceeded) Check(counted, "the game's equilibria");
  std::vector<std::int32_t> equilibria(static_cast<std::size_t>(equilibria_count) * kAgents);
  Check(FindPureEquilibria(model.game, kAgents, equilibria, &equilibria_count), "the game's equilibria");
  ThreadPool pool(static_cast<std::size_t>(options.threads));
  const MdpSizes model_sizes = model_mdps[0].sizes;
  const auto learn = [&](const TrajectoryStorage& observed, std::span<const std::uint8_t> visible, double budget,
                         PatrolLearned& learned) -> Status {
    const Deadline deadline = options.frozen_clock ? Deadline{} : platform::DeadlineAfterSeconds(budget);
    // The methods given the true reward have it whatever the transition learning does.
    if (PatrolKnowsWeights(options.method)) {
      for (std::int32_t i = 0; i < kAgents; ++i) {
        for (std::int32_t f = 0; f < kPatrolFeatures; ++f) {
          learned.weights[static_cast<std::size_t>(i * kPatrolFeatures + f)] = patrol.true_weights[static_cast<std::size_t>(f)];
        }
        learned.profile[static_cast<std::size_t>(i)] = kTrueProfile[i];
      }
      learned.interactions = true;
    }
    if (dbn_em) {
      std::vector<std::uint8_t> hidden(visible.size());
      for (std::size_t s = 0; s < visible.size(); ++s) hidden[s] = visible[s] != 0 ? 0 : 1;
      IRL_RETURN_IF_ERROR(
          LearnPatrollersTransitionsDbnEm(observed, candidates->view(), hidden, learned_t, kAgents, deadline, result));
      // At the deadline DBN_EM keeps its last complete table, and the search that follows stops
      // at once with its start, as every learner does when the mission's time runs out.
    } else if (learns_t) {
      IRL_RETURN_IF_ERROR(LearnPatrollersTransitions(observed, mdp, learned_t, kAgents, learned_successors,
                                                     options.shared_transitions, dynamics, result));
    }
    if (PatrolKnowsWeights(options.method)) return Status::kOk;
    if (PatrolUsesHiddenDataEm(options.method)) {
      return LearnByHiddenDataEm(options, model, model_mdps, observed, visible, equilibria, equilibria_count, budget, pool,
                                 learned, result);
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
    solver.seed = PatrolStreamSeed(options.seed, kPatrolStreamLearner);
    solver.optimizer.max_iterations = options.search_iterations;
    if (options.threads > 1) solver.executor = pool.executor();
    solver.optimizer.deadline = deadline;
    const std::vector<MdpSizes> sizes(kAgents, model_sizes);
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
    const Status status = SolveMirlStar(model, model_mdps, observed, solver, *workspace, learned.weights, &summary);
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

  HostArena observer_memory(PatrolObserverWorkspace::Bytes(model_sizes, kAgents, map, attempt.horizon, equilibria_count));
  PatrolObserverWorkspace workspace;
  Check(workspace.Create(observer_memory.arena(), model_sizes, kAgents, map, attempt.horizon, equilibria_count), "memory");
  HostTrajectories observed(kAgents, static_cast<std::size_t>(kAgents) * mission_steps);
  Rng observer_rng(PatrolStreamSeed(options.seed, kPatrolStreamObserver));
  Check(RunPatrolAttempt(map, *views, model, model_mdps, mission, options.observability, attempt, learn, clock, observer_rng,
                         workspace, observed, result.outcome),
        "the attempt");

  if (!options.observations.empty()) {
    const std::vector<std::int32_t> joint(static_cast<std::size_t>(observed.size()), 0);
    const Result<void> written = WriteDemonstrationsFile(options.observations, observed, joint);
    if (!written.ok()) throw std::invalid_argument("--observations: " + written.error().Message());
  }
  if (!options.picture.empty()) {
    DrawPatrolPicture(options.picture, map, mission, workspace, options.method == PatrolMethod::kRandom ? 0 : attempt.rollouts,
                      attempt.horizon, result.outcome);
  }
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
      Check(EvaluateLearnedPolicy(mdps[i], true_reward, std::span<const double>(workspace.stochastic).subspan(i * rows, rows),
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
  j["damaged_left_wheel"] =
      options.damaged_left_wheel > 0.0 ? nlohmann::ordered_json(options.damaged_left_wheel) : nlohmann::ordered_json(nullptr);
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
  j["lba"] = result.lba.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(result.MeanLba());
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
  if (options.method == PatrolMethod::kMirlStarTInt || options.method == PatrolMethod::kKnownRT) {
    j["feature_probabilities"] = result.feature_probabilities;
    j["error_model"] = result.error_model;
  }
  if (options.method == PatrolMethod::kDbnEm) {
    j["dbn_em_candidates"] = options.dbn_candidates == PatrolDbnCandidates::kAllStates ? "all" : "neighbours";
    j["dbn_em_iterations"] = result.dbn_em_iterations;
    j["dbn_em_log_likelihood"] = result.dbn_em_log_likelihood;
    j["dbn_em_rows_seen"] = result.dbn_em_rows_seen;
  }
  nlohmann::ordered_json path = nlohmann::ordered_json::array();
  for (std::int32_t k = 0; k < o.path_length; ++k) {
    const PatrolCell at = kPatrolSmallTask.at[static_cast<std::size_t>(o.observer_cells[k])];
    path.push_back({at.x, at.y});
  }
  j["path"] = path;
  return j.dump() + "\n";
}

}  // namespace irl::host
