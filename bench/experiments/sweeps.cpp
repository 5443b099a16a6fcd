#include "sweeps.hpp"

#include <cstdint>
#include <string>
#include <vector>

#include "trials.hpp"

namespace irl::experiments {

namespace {

std::string WeightsField(const std::vector<double>& weights) {
  std::string out;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (i > 0) out += ';';
    out += FormatDouble(weights[i]);
  }
  return out;
}

/// The status as a CSV field: its message in snake case ("ok", "capacity_exceeded", ...).
std::string StatusField(Status status) {
  std::string out;
  for (const char* c = StatusMessage(status); *c != '\0'; ++c) {
    const bool keep = (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9');
    if (keep) {
      out += *c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

const std::vector<std::string>& LearningColumns() {
  static const std::vector<std::string> columns = {"status",      "ile",         "lba",    "seconds", "iterations",
                                                   "hidden_steps", "total_steps", "weights"};
  return columns;
}

std::vector<std::string> LearningFields(const LearningOutcome& o) {
  return {StatusField(o.status),
          FormatDouble(o.metrics.ile),
          FormatDouble(o.metrics.lba),
          FormatDouble(o.seconds),
          FormatInt(o.iterations),
          FormatInt(o.hidden_steps),
          FormatInt(o.total_steps),
          WeightsField(o.weights)};
}

const ExperimentInfo* Find(const std::string& name) {
  for (const ExperimentInfo& info : Experiments()) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

/// Trials per point and the first seed, from --trials, --full and --seed.
bool TrialCounts(const ExperimentInfo& info, const Flags& flags, int* trials, std::uint64_t* first_seed,
                 std::string* error) {
  const int fallback = flags.Has("full") ? info.full_trials : info.default_trials;
  *trials = static_cast<int>(flags.Int("trials", fallback, 1, 1000000, error));
  *first_seed = static_cast<std::uint64_t>(flags.Int("seed", 1, 0, (1LL << 53), error));
  return error->empty();
}

/// A flag naming one of a few choices (`choices` says which, for the message): *value keeps
/// `fallback` when the flag is absent; false with the reason in *error if it names none.
template <class E>
bool ChoiceFlag(const Flags& flags, const char* name, bool (*parse)(const std::string&, E*), const char* choices,
                E fallback, E* value, std::string* error) {
  *value = fallback;
  if (!flags.Has(name)) return true;
  const std::string text = flags.String(name, "");
  if (parse(text, value)) return true;
  if (error->empty()) *error = std::string("--") + name + ": \"" + text + "\" is not one of " + choices;
  return false;
}

/// --irl-star-start zero|random.
bool IrlStarStartFlag(const Flags& flags, IrlStarStart fallback, IrlStarStart* start, std::string* error) {
  return ChoiceFlag(flags, "irl-star-start", ParseIrlStarStart, "zero, random", fallback, start, error);
}

/// Trials ordered trial by trial, so that a sweep cut short has every point at similar counts.
template <class PointList>
std::vector<TrialKey> Interleave(const PointList& points, int trials, std::uint64_t first_seed) {
  std::vector<TrialKey> keys;
  for (int t = 0; t < trials; ++t) {
    for (const std::vector<std::string>& point : points) {
      keys.push_back(TrialKey{point, t, first_seed + static_cast<std::uint64_t>(t)});
    }
  }
  return keys;
}

bool MakeRandomMdpSweep(const ExperimentInfo& info, const Flags& flags, bool occlusion, Sweep* sweep,
                        std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  const std::vector<int> points =
      occlusion ? flags.IntList("points", {0, 1, 2, 3, 4, 5, 6}, 0, 6, error)
                : flags.IntList("points", {1, 2, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100}, 1, 500, error);
  const int length = static_cast<int>(flags.Int("length", 10, 1, 16, error));
  const int trajectories = static_cast<int>(flags.Int("trajectories", 10, 1, 500, error));
  IrlStarStart start{};
  if (!IrlStarStartFlag(flags, RandomMdpTrial{}.irl_star_start, &start, error) || !error->empty()) return false;
  sweep->name = info.name;
  sweep->description = occlusion ? "IRL* on random 6x4 MDPs, " + std::to_string(trajectories) +
                                       " trajectories of length " + std::to_string(length) +
                                       ", 0-6 states occluded in every trajectory (Fig. 4.1)"
                                 : "IRL* on random 6x4 MDPs, trajectories of length " + std::to_string(length) +
                                       " (Fig. 2.6)";
  sweep->point_columns = {occlusion ? "occluded_states" : "trajectories"};
  sweep->result_columns = LearningColumns();
  sweep->config = "length=" + std::to_string(length) + ";irl_star_start=" + IrlStarStartName(start);
  if (occlusion) sweep->config += ";trajectories=" + std::to_string(trajectories);
  std::vector<std::vector<std::string>> keys;
  for (const int p : points) keys.push_back({FormatInt(p)});
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [occlusion, length, trajectories, start](const TrialKey& key) {
    RandomMdpTrial setup;
    setup.length = length;
    setup.irl_star_start = start;
    const int value = std::stoi(key.point[0]);
    setup.trajectories = occlusion ? trajectories : value;
    setup.occluded_states = occlusion ? value : 0;
    return LearningFields(RunRandomMdpTrial(setup, key.seed));
  };
  return true;
}

bool MakeFugitiveSweep(const ExperimentInfo& info, const Flags& flags, FugitiveOcclusion occlusion, Sweep* sweep,
                       std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  const std::vector<int> points = flags.IntList("points", {1, 2, 5, 10, 20, 30, 40, 50}, 1, 500, error);
  const int length = static_cast<int>(flags.Int("length", 5, 1, 16, error));
  IrlStarStart start{};
  if (!IrlStarStartFlag(flags, FugitiveTrial{}.irl_star_start, &start, error) || !error->empty()) return false;
  const std::vector<Learner> learners =
      occlusion == FugitiveOcclusion::kUav
          ? std::vector<Learner>{Learner::kHiddenDataEm}
          : std::vector<Learner>{Learner::kMaxEntDrop, Learner::kIrlStar, Learner::kHiddenDataEm};
  sweep->name = info.name;
  const char* what = occlusion == FugitiveOcclusion::kNone         ? "no occlusion (Fig. 4.4a)"
                     : occlusion == FugitiveOcclusion::kLastColumn ? "last column occluded (Fig. 4.4b)"
                                                                   : "UAV occlusion per trajectory (Fig. 4.4c)";
  sweep->description = std::string("fugitive grid, trajectories of ") + std::to_string(length) + " steps, " + what;
  sweep->point_columns = {"method", "trajectories"};
  sweep->result_columns = LearningColumns();
  sweep->config = std::string("occlusion=") + FugitiveOcclusionName(occlusion) + ";length=" + std::to_string(length) +
                  ";irl_star_start=" + IrlStarStartName(start);
  std::vector<std::vector<std::string>> keys;
  for (const Learner learner : learners) {
    for (const int p : points) keys.push_back({LearnerName(learner), FormatInt(p)});
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [occlusion, length, start](const TrialKey& key) {
    FugitiveTrial setup;
    setup.irl_star_start = start;
    if (!ParseLearner(key.point[0], &setup.learner)) setup.learner = Learner::kHiddenDataEm;
    setup.occlusion = occlusion;
    setup.trajectories = std::stoi(key.point[1]);
    setup.length = length;
    return LearningFields(RunFugitiveTrial(setup, key.seed));
  };
  return true;
}

bool MakeEStepSweep(const ExperimentInfo& info, const Flags& flags, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  const std::vector<int> points = flags.IntList("points", {2, 4, 6, 8, 10}, 1, 500, error);
  const std::vector<int> lengths = flags.IntList("lengths", {5, 6}, 1, 16, error);
  EStepTimingTrial base;
  base.hide_probability = flags.Double("hide-probability", base.hide_probability, 0.0, 1.0, error);
  base.em_iterations = static_cast<int>(flags.Int("em-iterations", base.em_iterations, 1, 1000, error));
  base.max_completions = static_cast<std::uint64_t>(
      flags.Int("max-completions", static_cast<long long>(base.max_completions), 1, 1LL << 40, error));
  base.time_limit_seconds = flags.Double("time-limit", base.time_limit_seconds, 0.0, 1e6, error);
  std::vector<const host::LearnerEntry*> methods;
  for (const std::string& name :
       SplitCsvLine(flags.String("methods", "hdem-enumerate,hdem-gibbs,hdem-exact"))) {
    const host::LearnerEntry* m = nullptr;
    if (!ParseEStepMethod(name, &m)) {
      if (error->empty()) *error = "--methods: unknown E-step \"" + name + "\"";
      return false;
    }
    methods.push_back(m);
  }
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->description = "fugitive grid, Hidden Data EM with " + std::to_string(base.em_iterations) +
                       " EM iterations, each step hidden with probability " + FormatDouble(base.hide_probability) +
                       "; time to learn by E-step (Fig. 4.6)";
  sweep->config = "hide_probability=" + FormatDouble(base.hide_probability) +
                  ";em_iterations=" + std::to_string(base.em_iterations) +
                  ";max_completions=" + std::to_string(base.max_completions) +
                  ";time_limit=" + FormatDouble(base.time_limit_seconds);
  sweep->point_columns = {"method", "length", "trajectories"};
  sweep->result_columns = {"status",      "cap",          "seconds",     "e_step_seconds", "completions",
                           "hidden_steps", "total_steps", "em_iterations", "gibbs_draws",   "ile",
                           "lba"};
  std::vector<std::vector<std::string>> keys;
  for (const host::LearnerEntry* m : methods) {
    for (const int length : lengths) {
      for (const int p : points) keys.push_back({EStepMethodName(m), FormatInt(length), FormatInt(p)});
    }
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base](const TrialKey& key) {
    EStepTimingTrial setup = base;
    if (!ParseEStepMethod(key.point[0], &setup.method)) setup.method = RegistryLearner("hdem-exact");
    setup.length = std::stoi(key.point[1]);
    setup.trajectories = std::stoi(key.point[2]);
    const EStepTimingOutcome o = RunEStepTimingTrial(setup, key.seed);
    return std::vector<std::string>{StatusField(o.status),
                                    o.cap,
                                    FormatDouble(o.seconds),
                                    FormatDouble(o.e_step_seconds),
                                    FormatDouble(o.completions),
                                    FormatInt(o.hidden_steps),
                                    FormatInt(o.total_steps),
                                    FormatInt(o.em_iterations),
                                    std::to_string(o.gibbs_draws),
                                    FormatDouble(o.metrics.ile),
                                    FormatDouble(o.metrics.lba)};
  };
  return true;
}

bool MakeBallSortingSweep(const ExperimentInfo& info, const Flags& flags, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  BallSortingTrial base;
  base.duration_pseudo_count = flags.Double("pseudo-count", base.duration_pseudo_count, 0.0, 1e6, error);
  base.irl_star_evaluations =
      static_cast<int>(flags.Int("irl-star-evaluations", base.irl_star_evaluations, 10, 1000000, error));
  if (!IrlStarStartFlag(flags, base.irl_star_start, &base.irl_star_start, error) || !error->empty()) return false;
  sweep->name = info.name;
  sweep->description =
      "ball sorting: 24 human demonstrations with grab and release hidden, weights transferred to the robot "
      "(Table 4.1)";
  sweep->config = "duration_pseudo_count=" + FormatDouble(base.duration_pseudo_count) +
                  ";irl_star_evaluations=" + std::to_string(base.irl_star_evaluations) +
                  ";irl_star_start=" + IrlStarStartName(base.irl_star_start);
  sweep->point_columns = {"method"};
  sweep->result_columns = {"status",      "sorted",       "wrong_bin",   "dropped",   "damaged",
                           "sim_sorted",  "sim_wrong_bin", "sim_dropped", "sim_damaged", "action_type0",
                           "action_type1", "action_type2", "action_type3", "seconds",   "weights"};
  std::vector<std::vector<std::string>> keys;
  for (const Learner l : {Learner::kMaxEntDrop, Learner::kIrlStar, Learner::kHiddenDataEm, Learner::kMaxEntComplete}) {
    keys.push_back({LearnerName(l)});
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base](const TrialKey& key) {
    BallSortingTrial setup = base;
    if (!ParseLearner(key.point[0], &setup.learner)) setup.learner = Learner::kHiddenDataEm;
    const BallSortingOutcome o = RunBallSortingTrial(setup, key.seed);
    std::vector<std::string> fields = {StatusField(o.status),
                                       FormatDouble(o.expected.sorted),
                                       FormatDouble(o.expected.wrong_bin),
                                       FormatDouble(o.expected.dropped),
                                       FormatDouble(o.expected.damaged),
                                       FormatDouble(o.simulated.sorted),
                                       FormatDouble(o.simulated.wrong_bin),
                                       FormatDouble(o.simulated.dropped),
                                       FormatDouble(o.simulated.damaged)};
    for (const std::int32_t a : o.robot_actions) fields.emplace_back(o.status == Status::kOk ? RobotActionName(a) : "");
    fields.push_back(FormatDouble(o.seconds));
    fields.push_back(WeightsField(std::vector<double>(o.weights.begin(), o.weights.end())));
    return fields;
  };
  return true;
}

bool MakeMStepSweep(const ExperimentInfo& info, const Flags& flags, bool timing, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  MStepTrial base;
  base.states = timing ? 25 : 6;
  // R8 sweeps the occluded states; R9 the trajectory length, with nothing occluded.
  const std::vector<int> points = timing ? flags.IntList("points", {10, 25, 50, 75, 100, 150}, 1, 512, error)
                                         : flags.IntList("points", {0, 1, 2, 3, 4, 5, 6}, 0, 6, error);
  base.trajectories = static_cast<int>(flags.Int("trajectories", 10, 1, 50, error));
  base.length = static_cast<int>(flags.Int("length", 10, 1, 150, error));
  // R9 times a fixed amount of work: exactly --em-iterations EM iterations (each one E-step and
  // one M-step of 10,000 updates). R8 lets EM stop when the weights settle, as SolveHiddenDataEm
  // does by default.
  base.em_iterations = static_cast<int>(flags.Int("em-iterations", timing ? 3 : 30, 1, 1000, error));
  base.weight_tolerance = timing ? 0.0 : base.weight_tolerance;
  base.sgd_iterations = static_cast<int>(flags.Int("sgd-iterations", base.sgd_iterations, 1, 100000000, error));
  if (!ChoiceFlag(flags, "sgd-policy", ParseSgdPolicy, "time_indexed, stationary", base.sgd_policy,
                  &base.sgd_policy, error) ||
      !ChoiceFlag(flags, "sgd-visitation", ParseSgdVisitation, "recursive, carried", base.sgd_visitation,
                  &base.sgd_visitation, error)) {
    return false;
  }
  std::vector<const host::MStepEntry*> methods;
  for (const std::string& name : SplitCsvLine(flags.String("methods", "sgd,sgd-approx,sgd-empirical"))) {
    const host::MStepEntry* m = nullptr;
    if (!ParseMStepMethod(name, &m)) {
      if (error->empty()) *error = "--methods: unknown M-step \"" + name + "\"";
      return false;
    }
    methods.push_back(m);
  }
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->description =
      timing ? "Hidden Data EM (Gibbs E-step) on random 25x4 MDPs, " + std::to_string(base.trajectories) +
                   " trajectories, no occlusion, " + std::to_string(base.em_iterations) +
                   " EM iterations; time to learn by M-step and trajectory length (Fig. 7.14)"
             : "Hidden Data EM (Gibbs E-step) on random 6x4 MDPs, " + std::to_string(base.trajectories) +
                   " trajectories of length " + std::to_string(base.length) +
                   ", 0-6 states occluded; ILE by M-step (Fig. 7.13)";
  sweep->point_columns = {"method", timing ? "length" : "occluded_states"};
  sweep->result_columns = {"status",        "ile",         "lba",         "seconds",
                           "m_step_seconds", "em_iterations", "hidden_steps", "total_steps"};
  // R9 is about time: it also records the thread CPU time, which a busy machine does not inflate.
  if (timing) {
    sweep->result_columns.emplace_back("cpu_seconds");
    sweep->result_columns.emplace_back("m_step_cpu_seconds");
  }
  sweep->config = "states=" + std::to_string(base.states) + ";trajectories=" + std::to_string(base.trajectories) +
                  (timing ? std::string() : ";length=" + std::to_string(base.length)) +
                  ";e_step=" + EStepMethodName(base.e_step) + ";em_iterations=" + std::to_string(base.em_iterations) +
                  ";weight_tolerance=" + FormatDouble(base.weight_tolerance) +
                  ";sgd_iterations=" + std::to_string(base.sgd_iterations) +
                  ";sgd_policy=" + SgdPolicyName(base.sgd_policy) +
                  ";sgd_visitation=" + SgdVisitationName(base.sgd_visitation);
  std::vector<std::vector<std::string>> keys;
  for (const host::MStepEntry* m : methods) {
    for (const int p : points) keys.push_back({MStepMethodName(m), FormatInt(p)});
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base, timing](const TrialKey& key) {
    MStepTrial setup = base;
    if (!ParseMStepMethod(key.point[0], &setup.method)) setup.method = RegistryMStep("sgd-empirical");
    (timing ? setup.length : setup.occluded_states) = std::stoi(key.point[1]);
    const MStepOutcome o = RunMStepTrial(setup, key.seed);
    std::vector<std::string> fields = {StatusField(o.status),         FormatDouble(o.metrics.ile),
                                       FormatDouble(o.metrics.lba),   FormatDouble(o.seconds),
                                       FormatDouble(o.m_step_seconds), FormatInt(o.em_iterations),
                                       FormatInt(o.hidden_steps),     FormatInt(o.total_steps)};
    if (timing) {
      fields.push_back(FormatDouble(o.cpu_seconds));
      fields.push_back(FormatDouble(o.m_step_cpu_seconds));
    }
    return fields;
  };
  return true;
}

bool MakePatrolWheelSweep(const ExperimentInfo& info, const Flags& flags, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  PatrolWheelTrial base;
  base.trajectories = static_cast<int>(flags.Int("trajectories", base.trajectories, 1, 40, error));
  base.length = static_cast<int>(flags.Int("length", base.length, 2, 200, error));
  base.damaged_left_wheel = flags.Double("damaged-wheel", base.damaged_left_wheel, 0.5, 1.0, error);
  base.first_visible_cell =
      static_cast<int>(flags.Int("first-visible-cell", base.first_visible_cell, 0, kPatrolCells - 1, error));
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->description = "two patrollers on the 124-state patrol map, J's left wheel damaged or not; exact "
                       "transition-feature probabilities and the error model by likelihood (Figs. 7.17b, c; "
                       "section 7.3.2)";
  sweep->point_columns = {"condition"};
  sweep->result_columns = {"status"};
  for (const char* who : {"i", "j"}) {
    for (const char* f : kPatrolTransitionFeatureNames) sweep->result_columns.push_back(std::string(who) + "_" + f);
    for (const char* c : {"error_model", "transitions", "unintended", "constraints"}) {
      sweep->result_columns.push_back(std::string(who) + "_" + c);
    }
  }
  sweep->result_columns.emplace_back("seconds");
  sweep->config = "trajectories=" + std::to_string(base.trajectories) + ";length=" + std::to_string(base.length) +
                  ";healthy=" + FormatDouble(base.healthy) + ";floor=" + FormatDouble(base.floor) +
                  ";damaged_left_wheel=" + FormatDouble(base.damaged_left_wheel) +
                  ";visible_cells=" + std::to_string(base.first_visible_cell) + "-" +
                  std::to_string(kPatrolCells - 1) + ";solver=exact;error_model=stop";
  const std::vector<std::vector<std::string>> keys = {{"damaged"}, {"intact"}};
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base](const TrialKey& key) {
    PatrolWheelTrial setup = base;
    setup.damaged = key.point[0] == "damaged";
    const PatrolWheelOutcome o = RunPatrolWheelTrial(setup, key.seed);
    std::vector<std::string> fields = {StatusField(o.status)};
    for (const PatrollerEstimate* e : {&o.i, &o.j}) {
      for (const double p : e->probabilities) fields.push_back(FormatDouble(p));
      fields.emplace_back(ErrorModelField(e->error_model));
      fields.push_back(FormatInt(e->transitions));
      fields.push_back(FormatInt(e->unintended));
      fields.push_back(FormatInt(e->constraints));
    }
    fields.push_back(FormatDouble(o.seconds));
    return fields;
  };
  return true;
}

/// r10 and r11: interacting patrollers by observability; r10 records each method's LBA, r11
/// mirl-star-int's omega entropy after each of its Nelder-Mead iterations. r12: solve time by
/// the number of patrollers.
bool MakeMultiPatrolSweep(const ExperimentInfo& info, const Flags& flags, int which, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  MultiPatrolTrial base;
  base.trajectories = static_cast<int>(flags.Int("trajectories", base.trajectories, 1, 8, error));
  base.length = static_cast<int>(flags.Int("length", base.length, 2, 400, error));
  base.max_iterations = static_cast<int>(flags.Int("iterations", base.max_iterations, 1, 4000, error));
  base.rollouts = static_cast<int>(flags.Int("rollouts", base.rollouts, 1, 1000, error));
  base.threads = static_cast<int>(flags.Int("learner-threads", base.threads, 1, 16, error));
  const std::vector<double> levels =
      flags.DoubleList("points", {0.14, 0.29, 0.48, 0.71, 1.0}, 0.0, 1.0, error);
  const std::vector<int> agent_counts = flags.IntList("agents", {2, 3, 4}, 2, 4, error);
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->config = "trajectories=" + std::to_string(base.trajectories) + ";length=" + std::to_string(base.length) +
                  ";iterations=" + std::to_string(base.max_iterations) + ";rollouts=" + std::to_string(base.rollouts) +
                  ";learner_threads=" + std::to_string(base.threads) + ";equilibrium=" + std::to_string(base.equilibrium);
  std::vector<std::vector<std::string>> keys;
  if (which == 12) {
    sweep->description = "mIRL*+Int on the 124-state patrol map with 2 to 4 patrollers playing the hallway game of "
                         "Table 6.1, observability 0.48: solve time (section 7.1.6, Fig. 7.9)";
    sweep->point_columns = {"agents"};
    sweep->result_columns = {"status", "equilibria", "seconds", "iterations", "evaluations", "lba", "identified"};
    for (const int a : agent_counts) keys.push_back({FormatInt(a)});
  } else {
    sweep->description = std::string("two patrollers on the 124-state patrol map playing (Sidestep, Stop) of Table "
                                     "6.1, the observer seeing the cells nearest the centre; ") +
                         (which == 10 ? "LBA of mIRL*, mIRL*+ne and mIRL*+Int (section 7.1.3, Fig. 7.4)"
                                      : "entropy of mIRL*+Int's omega after each Nelder-Mead iteration (section "
                                        "7.1.5, Fig. 7.8)");
    sweep->point_columns = {"observability"};
    if (which == 10) {
      sweep->result_columns = {"status", "visible_cells", "interacting_steps", "observed_interacting",
                               "mirl_star_lba", "mirl_star_ne_lba", "mirl_star_int_lba", "identified",
                               "omega_true", "mirl_star_seconds", "mirl_star_ne_seconds", "mirl_star_int_seconds"};
    } else {
      sweep->result_columns = {"status", "visible_cells", "identified", "iterations"};
      for (int k = 1; k <= base.max_iterations; ++k) sweep->result_columns.push_back("entropy_" + std::to_string(k));
    }
    for (const double p : levels) keys.push_back({FormatDouble(p)});
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base, which](const TrialKey& key) {
    MultiPatrolTrial setup = base;
    if (which == 12) {
      setup.agents = std::stoi(key.point[0]);
      setup.observability = 0.48;
      setup.run_plain = false;
      setup.run_known = false;
    } else {
      setup.observability = std::stod(key.point[0]);
      setup.run_plain = which == 10;
      setup.run_known = which == 10;
    }
    const MultiPatrolOutcome o = RunMultiPatrolTrial(setup, key.seed);
    const MultiPatrolMethod& w = o.weighted;
    const Status status = o.status != Status::kOk ? o.status
                          : o.plain.status != Status::kOk ? o.plain.status
                          : o.known.status != Status::kOk ? o.known.status
                                                          : w.status;
    const std::string identified =
        w.equilibrium < 0 ? std::string() : FormatInt(w.equilibrium == setup.equilibrium % std::max(o.equilibria, 1) ? 1 : 0);
    if (which == 12) {
      return std::vector<std::string>{StatusField(status), FormatInt(o.equilibria), FormatDouble(w.seconds),
                                      FormatInt(w.iterations), FormatInt(w.evaluations), FormatDouble(w.lba),
                                      identified};
    }
    if (which == 10) {
      return std::vector<std::string>{StatusField(status),        FormatInt(o.visible_cells),
                                      FormatInt(o.interacting_steps), FormatInt(o.observed_interacting),
                                      FormatDouble(o.plain.lba),  FormatDouble(o.known.lba),
                                      FormatDouble(w.lba),        identified,
                                      FormatDouble(w.omega_true), FormatDouble(o.plain.seconds),
                                      FormatDouble(o.known.seconds), FormatDouble(w.seconds)};
    }
    std::vector<std::string> fields = {StatusField(status), FormatInt(o.visible_cells), identified,
                                       FormatInt(w.iterations)};
    for (int k = 0; k < setup.max_iterations; ++k) {
      fields.push_back(static_cast<std::size_t>(k) < w.entropy.size() ? FormatDouble(w.entropy[static_cast<std::size_t>(k)])
                                                                      : std::string());
    }
    return fields;
  };
  return true;
}

bool MakeSolverAgreementSweep(const ExperimentInfo& info, const Flags& flags, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  SolverAgreementTrial base;
  base.trajectories = static_cast<int>(flags.Int("trajectories", base.trajectories, 1, 640, error));
  base.length = static_cast<int>(flags.Int("length", base.length, 2, 400, error));
  base.repeats = static_cast<int>(flags.Int("repeats", base.repeats, 1, 1000, error));
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->description = "exact against Bernstein (degree 4) transition-feature programs with 4, 124 and 496 "
                       "constraints on the patrol map: agreement and time (section 7.3.5, Fig. 7.19)";
  sweep->point_columns = {"constraints_nominal"};
  sweep->result_columns = {"status",          "features",         "constraints",        "transitions",
                           "mean_abs_difference", "exact_truth_error", "bernstein_truth_error", "exact_seconds",
                           "bernstein_seconds", "exact_residual",   "bernstein_residual",
                           "full_range_difference", "full_range_truth_error"};
  sweep->config = "trajectories=" + std::to_string(base.trajectories) + ";length=" + std::to_string(base.length) +
                  ";truth=" + FormatDouble(base.low) + "-" + FormatDouble(base.high) +
                  ";policy=uniform;error_model=other-actions;repeats=" + std::to_string(base.repeats);
  std::vector<std::vector<std::string>> keys;
  for (std::int32_t k = 0; k < kPatrolFeaturePrograms; ++k) {
    keys.push_back({FeatureProgramName(static_cast<PatrolFeatureProgram>(k))});
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base](const TrialKey& key) {
    SolverAgreementTrial setup = base;
    if (!ParseFeatureProgram(key.point[0], &setup.program)) setup.program = PatrolFeatureProgram::kPerAction;
    const SolverAgreementOutcome o = RunSolverAgreementTrial(setup, key.seed);
    return std::vector<std::string>{StatusField(o.status),          FormatInt(o.features),
                                    FormatInt(o.constraints),       FormatInt(o.transitions),
                                    FormatDouble(o.mean_abs_difference), FormatDouble(o.exact_truth_error),
                                    FormatDouble(o.bernstein_truth_error), FormatDouble(o.exact_seconds),
                                    FormatDouble(o.bernstein_seconds), FormatDouble(o.exact_residual),
                                    FormatDouble(o.bernstein_residual), FormatDouble(o.full_range_difference),
                                    FormatDouble(o.full_range_truth_error)};
  };
  return true;
}

/// The l2 sweep: for each expert, IRL* once and, at each L2 weight, MaxEnt with the hidden steps
/// dropped, Hidden Data EM exact at each restart count and Hidden Data EM Gibbs at its defaults.
bool MakeL2Sweep(const ExperimentInfo& info, const Flags& flags, Sweep* sweep, std::string* error) {
  int trials = 0;
  std::uint64_t seed = 0;
  if (!TrialCounts(info, flags, &trials, &seed, error)) return false;
  const std::vector<double> weights =
      flags.DoubleList("points", {0.0, 0.01, 0.1, 0.3, 1.0, 3.0, 10.0}, 0.0, 1e6, error);
  const std::vector<int> restarts = flags.IntList("restarts", {1, 3, 10}, 1, 1000, error);
  L2Trial base;
  base.trajectories = static_cast<int>(flags.Int("trajectories", base.trajectories, 1, 500, error));
  base.length = static_cast<int>(flags.Int("length", base.length, 1, 16, error));
  base.occluded_states = static_cast<int>(flags.Int("occluded-states", base.occluded_states, 0, 6, error));
  if (!error->empty()) return false;
  sweep->name = info.name;
  sweep->description = "MaxEnt (hidden steps dropped), IRL* and Hidden Data EM (exact and Gibbs) on random 6x4 "
                       "MDPs, optimal and soft experts, " + std::to_string(base.trajectories) +
                       " trajectories of length " + std::to_string(base.length) + ", " +
                       std::to_string(base.occluded_states) +
                       " states hidden (R2's permutation), by L2 weight; Hidden Data EM exact by restarts, with a "
                       "second seed";
  sweep->point_columns = {"expert", "method", "l2", "restarts"};
  sweep->result_columns = {"status",       "ile",        "lba",        "max_abs_weight",
                           "at_cap",       "entropy",    "seconds",    "iterations",
                           "second_seed_same_policy", "second_seed_ile", "hidden_steps", "total_steps",
                           "weights"};
  sweep->config = "trajectories=" + std::to_string(base.trajectories) + ";length=" + std::to_string(base.length) +
                  ";occluded_states=" + std::to_string(base.occluded_states);
  std::vector<std::vector<std::string>> keys;
  for (const ExpertKind expert : {ExpertKind::kOptimal, ExpertKind::kSoft}) {
    const std::string who = ExpertKindName(expert);
    // IRL* has no L2 term and no restarts: one run per expert.
    keys.push_back({who, L2MethodName(L2Method::kIrlStar), "none", "1"});
    for (const double l2 : weights) {
      const std::string w = FormatDouble(l2);
      keys.push_back({who, L2MethodName(L2Method::kMaxEntDrop), w, "1"});
      for (const int r : restarts) keys.push_back({who, L2MethodName(L2Method::kHdemExact), w, FormatInt(r)});
      keys.push_back({who, L2MethodName(L2Method::kHdemGibbs), w, FormatInt(HiddenDataEmOptions{}.restarts)});
    }
  }
  sweep->trials = Interleave(keys, trials, seed);
  sweep->run = [base](const TrialKey& key) {
    L2Trial setup = base;
    if (!ParseExpertKind(key.point[0], &setup.expert)) setup.expert = ExpertKind::kOptimal;
    if (!ParseL2Method(key.point[1], &setup.method)) setup.method = L2Method::kHdemExact;
    setup.l2 = key.point[2] == "none" ? 0.0 : std::stod(key.point[2]);
    setup.restarts = std::stoi(key.point[3]);
    const L2Outcome o = RunL2Trial(setup, key.seed);
    const bool exact = setup.method == L2Method::kHdemExact && o.status == Status::kOk;
    return std::vector<std::string>{StatusField(o.status),
                                    FormatDouble(o.metrics.ile),
                                    FormatDouble(o.metrics.lba),
                                    FormatDouble(o.max_abs_weight),
                                    FormatInt(o.at_cap ? 1 : 0),
                                    FormatDouble(o.entropy),
                                    FormatDouble(o.seconds),
                                    FormatInt(o.iterations),
                                    exact ? FormatInt(o.second_seed_same_policy ? 1 : 0) : std::string(),
                                    exact ? FormatDouble(o.second_seed_ile) : std::string(),
                                    FormatInt(o.hidden_steps),
                                    FormatInt(o.total_steps),
                                    WeightsField(o.weights)};
  };
  return true;
}

}  // namespace

const std::vector<ExperimentInfo>& Experiments() {
  static const std::vector<ExperimentInfo> experiments = {
      {"r1", "Fig. 2.6", 1000, 1000, "--points N,N,... (trajectory counts), --length L, --irl-star-start zero|random"},
      {"r2", "Fig. 4.1", 1000, 1000,
       "--points K,K,... (occluded states), --trajectories N, --length L, --irl-star-start zero|random"},
      {"r3", "Fig. 4.4a", 100, 1000, "--points N,N,... (trajectory counts), --length L, --irl-star-start zero|random"},
      {"r4", "Fig. 4.4b", 100, 1000, "--points N,N,... (trajectory counts), --length L, --irl-star-start zero|random"},
      {"r5", "Fig. 4.4c", 100, 1000, "--points N,N,... (trajectory counts), --length L"},
      {"r6", "Fig. 4.6", 30, 200,
       "--points N,N,... (trajectory counts), --lengths L,L, --methods hdem-enumerate,hdem-gibbs,hdem-exact[,hdem-blocked,hdem-blocked-3], "
       "--hide-probability P, --em-iterations K, --max-completions C, --time-limit S"},
      {"r7", "Table 4.1", 100, 1000, "--pseudo-count C, --irl-star-evaluations E, --irl-star-start zero|random"},
      {"r8", "Fig. 7.13", 30, 1000,
       "--points K,K,... (occluded states), --methods sgd,sgd-approx,sgd-empirical[,aeg], --trajectories N, "
       "--length L, --em-iterations K (at most), --sgd-iterations U, --sgd-policy stationary|time-indexed, "
       "--sgd-visitation recursive|carried"},
      {"r9", "Fig. 7.14", 10, 20,
       "--points L,L,... (trajectory lengths), --methods sgd,sgd-approx,sgd-empirical[,aeg], --trajectories N, "
       "--em-iterations K (exactly), --sgd-iterations U, --sgd-policy stationary|time-indexed, "
       "--sgd-visitation recursive|carried"},
      {"r10", "Fig. 7.4", 30, 200,
       "--points P,P,... (observabilities), --trajectories N, --length L, --iterations K (Nelder-Mead), "
       "--rollouts R, --learner-threads T (the learner's own pool, besides --threads trials at once)"},
      {"r11", "Fig. 7.8", 30, 30,
       "--points P,P,... (observabilities), --trajectories N, --length L, --iterations K (Nelder-Mead), "
       "--rollouts R, --learner-threads T (the learner's own pool, besides --threads trials at once)"},
      {"r12", "Fig. 7.9", 10, 10,
       "--agents N,N,... (2 to 4), --trajectories N, --length L, --iterations K (Nelder-Mead), --rollouts R, "
       "--learner-threads T (time with --threads 1 --learner-threads 2)"},
      {"r16", "Fig. 7.17", 100, 1000,
       "--trajectories N, --length L, --damaged-wheel P (J's left wheel), --first-visible-cell C (covers R17)"},
      {"r18", "Fig. 7.19", 1110, 1110, "--trajectories N, --length L, --repeats K (solves timed per trial)"},
      {"l2", "defaults", 50, 200,
       "--points X,X,... (L2 prior precisions, default 0,0.01,0.1,0.3,1,3,10), --restarts R,R,... (Hidden Data "
       "EM exact, default 1,3,10), --trajectories N, --length L, --occluded-states K (hidden: the first K, default "
       "2, of R2's random permutation of the states, drawn from each trial's seed)"},
  };
  return experiments;
}

const std::vector<std::string>& ExtraValueFlags() {
  static const std::vector<std::string> flags = {"length",        "trajectories",    "lengths",
                                                 "methods",       "hide-probability", "em-iterations",
                                                 "max-completions", "time-limit",    "pseudo-count",
                                                 "irl-star-evaluations", "irl-star-start",
                                                 "sgd-iterations", "sgd-policy",      "sgd-visitation",
                                                 "damaged-wheel", "first-visible-cell", "repeats",
                                                 "restarts",      "occluded-states", "iterations",
                                                 "rollouts",      "learner-threads", "agents"};
  return flags;
}

bool TakesFlag(const std::string& experiment, const std::string& flag) {
  for (const ExperimentInfo& e : Experiments()) {
    if (experiment != e.name) continue;
    // The help line lists the sweep's flags: "--flag" followed by a space, a comma or its end.
    const std::string text = e.extra_flags;
    const std::string wanted = "--" + flag;
    for (std::size_t at = text.find(wanted); at != std::string::npos; at = text.find(wanted, at + 1)) {
      const std::size_t end = at + wanted.size();
      if (end == text.size() || text[end] == ' ' || text[end] == ',') return true;
    }
  }
  return false;
}

bool MakeSweep(const std::string& name, const Flags& flags, Sweep* sweep, std::string* error) {
  const ExperimentInfo* info = Find(name);
  if (info == nullptr) {
    *error = "unknown experiment \"" + name + "\"";
    return false;
  }
  if (name == "r1") return MakeRandomMdpSweep(*info, flags, false, sweep, error);
  if (name == "r2") return MakeRandomMdpSweep(*info, flags, true, sweep, error);
  if (name == "r3") return MakeFugitiveSweep(*info, flags, FugitiveOcclusion::kNone, sweep, error);
  if (name == "r4") return MakeFugitiveSweep(*info, flags, FugitiveOcclusion::kLastColumn, sweep, error);
  if (name == "r5") return MakeFugitiveSweep(*info, flags, FugitiveOcclusion::kUav, sweep, error);
  if (name == "r6") return MakeEStepSweep(*info, flags, sweep, error);
  if (name == "r8") return MakeMStepSweep(*info, flags, false, sweep, error);
  if (name == "r9") return MakeMStepSweep(*info, flags, true, sweep, error);
  if (name == "r16") return MakePatrolWheelSweep(*info, flags, sweep, error);
  if (name == "r18") return MakeSolverAgreementSweep(*info, flags, sweep, error);
  if (name == "r10") return MakeMultiPatrolSweep(*info, flags, 10, sweep, error);
  if (name == "r11") return MakeMultiPatrolSweep(*info, flags, 11, sweep, error);
  if (name == "r12") return MakeMultiPatrolSweep(*info, flags, 12, sweep, error);
  if (name == "l2") return MakeL2Sweep(*info, flags, sweep, error);
  return MakeBallSortingSweep(*info, flags, sweep, error);
}

}  // namespace irl::experiments
