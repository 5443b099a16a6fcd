#include "patrol_onboard.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/domains/domains.hpp"
#include "irl/dynamics/error_models.hpp"
#include "irl/dynamics/exact_feature_solver.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/irl.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/multi/multi_hidden_data_em.hpp"
#include "irl/platform/clock.hpp"
#include "irl/platform/output.hpp"

namespace irl::firmware {

namespace {

#include "patrol_log.inc"

// ---- The problem, fixed at compile time ----------------------------------------------------------

constexpr std::int32_t kAgents = 2;
static_assert(kPatrolLogAgents == kAgents, "the log holds two patrollers");
constexpr std::size_t kWidth = kAgents;
constexpr MdpSizes kSizes = PatrolOptions::sizes();
constexpr std::array<MdpSizes, kWidth> kAgentSizes{kSizes, kSizes};
constexpr std::size_t kFeatures = kPatrolFeatures;
constexpr std::size_t kStates = kPatrolStates;
constexpr const PatrolTaskMap& kMap = kPatrolSmallTask;

/// The attempt the log comes from (`irl patrol --seed 7 --observe 180 --observability 0.5`): its
/// seed draws the learner's and the forecast's random numbers as irl patrol's does.
constexpr std::uint64_t kSeed = kPatrolLogSeed;
constexpr double kObservability = kPatrolLogObservability;
/// Steps of the time-extended MDP (section 7.1.1) and projections averaged by the forecast.
constexpr std::int32_t kHorizon = 60;
constexpr std::int32_t kForecastRollouts = 1;
/// Room for the hallway game's pure equilibria: it has 5 (FindPureEquilibria fails on more).
constexpr std::int32_t kMaxEquilibria = 5;

constexpr MirlStarCapacity LearnerCapacity() {
  MirlStarCapacity c;
  c.agents = kAgents;
  c.equilibria = kMaxEquilibria;
  c.trajectories = kWidth;
  c.steps = kWidth * static_cast<std::size_t>(kPatrolLogSteps);
  c.horizon = kPatrolLogSteps;
  c.trace_rows = 0;
  c.per_agent_searches = false;  // mIRL*+Int searches all agents' weights at once
  return c;
}
constexpr MirlStarCapacity kLearnerCapacity = LearnerCapacity();

/// Multi-agent Hidden Data EM with Blocked Gibbs (section 6.3), the equilibrium learned among
/// the game's (`irl patrol --method mhdem-int`): one joint trajectory, the stationary M-step.
constexpr MultiHiddenDataEmCapacity HiddenDataEmCapacity() {
  MultiHiddenDataEmCapacity c;
  c.agents = kAgents;
  c.horizon = kPatrolLogSteps;
  c.joint_trajectories = 1;
  c.equilibria = kMaxEquilibria;
  // A Blocked draw weighs one agent's hidden state-actions: at most S x A, which Bytes() and
  // Create() always leave room for.
  c.block_candidates = 0;
  return c;
}
constexpr MultiHiddenDataEmCapacity kHiddenDataEmCapacity = HiddenDataEmCapacity();

/// The transition-feature program: the differential-drive mapping's 4 features, whose 4
/// distinct feature sets (one per action) are its constraints (section 7.3.1).
constexpr std::int32_t kTransitionFeatures = kPatrolTransitionFeatures;
constexpr std::int32_t kMaxConstraints = 4;

/// Every workspace, sized from the workspaces' own Bytes(). The two learners run one after the
/// other and share one region.
constexpr std::size_t kMirlStarBytes = MirlStarWorkspace::Bytes(kAgentSizes, kLearnerCapacity);
constexpr std::size_t kHiddenDataEmBytes = MultiHiddenDataEmWorkspace::Bytes(kAgentSizes, kHiddenDataEmCapacity);
constexpr std::size_t kLearnerBytes = kMirlStarBytes > kHiddenDataEmBytes ? kMirlStarBytes : kHiddenDataEmBytes;
constexpr std::size_t kObserverBytes = PatrolObserverWorkspace::Bytes(kSizes, kAgents, kMap, kHorizon);
constexpr std::size_t kDynamicsBytes = PatrolDynamicsBytes(kMaxConstraints);

/// The RAM budget of the whole image (data, bss and stack) is 256 KiB; the workspaces must leave
/// room in it for the stack and the rest of the program. The model is constant (flash).
constexpr std::size_t kWorkspaceBudget = 192 * 1024;
static_assert(kLearnerBytes + kObserverBytes + kDynamicsBytes <= kWorkspaceBudget,
              "the observer's workspaces do not fit the 192 KiB left for them");

// ---- Static storage, as on the robot --------------------------------------------------------------

/// The patrollers' MDP and what a patroller sees from each state, filled by the compiler.
constexpr PatrolMdpTables kModel = MakePatrolMdpTables(PatrolOptions{});
constexpr PatrolViewTable kViews(kMap);
FixedTrajectories<kAgents, kAgents * kPatrolLogSteps> g_observed;
FixedArena<kLearnerBytes> g_learner_memory;
FixedArena<kObserverBytes> g_observer_memory;
FixedArena<kDynamicsBytes> g_dynamics_memory;
TransitionFeatures<kPatrolStates, kPatrolActions> g_transition_model;
double g_state_xy[2 * kStates];
FeatureConstraint g_constraints[kMaxConstraints];
double g_feature_probabilities[kTransitionFeatures];
MirlStarWorkspace g_learner;
MultiHiddenDataEmWorkspace g_hidden_data_em;
double g_hdem_weights[kWidth * kFeatures];
std::uint8_t g_hidden_candidates[kWidth * kStates];
PatrolObserverWorkspace g_observer;
std::uint8_t g_visible[kStates];
std::uint8_t g_observed_states[kWidth * kStates];
std::int32_t g_equilibria[kMaxEquilibria * kAgents];
std::int32_t g_positions[kWidth * (kHorizon + 1)];
const PatrolInteraction g_game;

using Line = TextBuffer<1024>;
bool g_truncated = false;

void Emit(Line& line) {
  line.Append('\n');
  g_truncated = g_truncated || line.truncated();
  platform::WriteText(line.c_str());
}

/// `  "name": ` at the start of a member's line.
Line Member(const char* name) {
  Line line;
  line.Append("  \"").Append(name).Append("\": ");
  return line;
}

void AppendQuoted(Line& line, const char* text) { line.Append('"').Append(text).Append('"'); }

/// A JSON number with 9 decimals: for people; the bits members are exact.
void AppendNumber(Line& line, double value) { line.AppendFixed(value, 9); }

void AppendBits(Line& line, double value) {
  line.Append('"').AppendHexBits(value).Append('"');
}

/// `[x, y, ...]`: as numbers, or as quoted bit patterns.
void AppendArray(Line& line, std::span<const double> values, bool bits) {
  line.Append('[');
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) line.Append(", ");
    if (bits) {
      AppendBits(line, values[k]);
    } else {
      AppendNumber(line, values[k]);
    }
  }
  line.Append(']');
}

// ---- The stack's high-water mark (Cortex-M: by painting) ----------------------------------------

#if defined(IRL_FIRMWARE_PAINT_STACK)
extern "C" std::uint32_t irl_bss_end[];
extern "C" std::uint32_t irl_stack_top[];
constexpr std::uint32_t kPaint = 0xC5AC5AC5u;

/// Fills the free RAM between the end of .bss and a little below the stack pointer with kPaint.
[[gnu::noinline]] void PaintStack() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = irl_bss_end; p + 64 < sp; ++p) *p = kPaint;
}

/// Bytes of stack used since PaintStack: from the top of RAM down to the lowest word not still
/// painted. The 256 bytes PaintStack leaves below its stack pointer count as used, so it errs high.
std::size_t StackHighWater() {
  const std::uint32_t* p = irl_bss_end;
  while (p < irl_stack_top && *p == kPaint) ++p;
  return static_cast<std::size_t>(irl_stack_top - p) * sizeof(std::uint32_t);
}
#endif

const char* TargetName() {
#if defined(IRL_FIRMWARE_TARGET)
  return IRL_FIRMWARE_TARGET;
#else
  return "host";
#endif
}

// ---- The run ---------------------------------------------------------------------------------------

struct Report {
  Status status = Status::kOk;
  const char* failed_step = "";
  MirlStarSummary summary{};
  double omega[kMaxEquilibria]{};
  MultiHiddenDataEmSummary hdem{};
  std::int32_t hdem_profile[kWidth]{};
  std::int32_t observed_steps = 0;
  std::int32_t equilibria = 0;
  PatrolSighting sightings[kWidth]{};
  std::int32_t now = 0;
  double start_value = 0.0;
  std::int32_t start_step = -1;
  std::uint64_t learn_ns = 0;
  std::uint64_t predict_ns = 0;
  std::uint64_t dynamics_ns = 0;
  std::uint64_t hdem_ns = 0;
  /// Core cycles of the four parts (learning, prediction and planning, transition learning,
  /// Hidden Data EM), where the target counts them (platform::HasCycleCounter).
  std::uint64_t cycles[4]{};
  ObservedTransitionCounts transitions{};
  FeatureProbabilitySummary feature_solve{};
  ErrorModelSelection error_model{};
};

bool Fail(Report& r, const char* step, Status status) {
  r.status = status;
  r.failed_step = step;
  return false;
}
#define IRL_FIRMWARE_STEP(report, step, expression)                       \
  do {                                                                     \
    const Status step_status = (expression);                               \
    if (step_status != Status::kOk) return Fail(report, step, step_status); \
  } while (false)

/// The log as a joint trajectory (a part per patroller), checked against the observer's view:
/// a seen state must be one it can see.
bool LoadObservations(Report& r) {
  IRL_FIRMWARE_STEP(r, "view", PatrolVisibleStates(kMap, kObservability, g_visible));
  g_observed.Clear();
  for (std::int32_t i = 0; i < kAgents; ++i) {
    IRL_FIRMWARE_STEP(r, "observations", g_observed.Begin(i));
    for (std::int32_t t = 0; t < kPatrolLogSteps; ++t) {
      const std::int32_t s = kPatrolLog[i][t][0];
      const std::int32_t a = kPatrolLog[i][t][1];
      if (s != kHidden && (s < 0 || s >= kPatrolStates || g_visible[static_cast<std::size_t>(s)] == 0)) {
        return Fail(r, "observations", Status::kIndexOutOfRange);
      }
      IRL_FIRMWARE_STEP(r, "observations", g_observed.Append(s == kHidden ? Step{} : Step{s, a}));
      r.observed_steps += s == kHidden ? 0 : 1;
    }
  }
  for (std::size_t i = 0; i < kWidth; ++i) {
    for (std::size_t s = 0; s < kStates; ++s) g_observed_states[i * kStates + s] = g_visible[s];
  }
  return true;
}

bool Learn(const InteractionModel& model, std::span<const MdpView> mdps, Report& r) {
  IRL_FIRMWARE_STEP(r, "equilibria", FindPureEquilibria(model.game, kAgents, g_equilibria, &r.equilibria));
  IRL_FIRMWARE_STEP(r, "learner memory", g_learner.Create(g_learner_memory.arena(), kAgentSizes, kLearnerCapacity));
  MirlStarOptions options;
  options.interaction = InteractionHandling::kWeighted;
  options.equilibria = std::span<const std::int32_t>(g_equilibria, static_cast<std::size_t>(r.equilibria) * kWidth);
  options.observed_states = g_observed_states;
  options.seed = PatrolStreamSeed(kSeed, kPatrolStreamLearner);
  options.optimizer.max_iterations = kPatrolMirlStarIterations;
  for (double& w : g_observer.weights) w = 0.0;
  IRL_FIRMWARE_STEP(r, "mirl-star-int",
                    SolveMirlStar(model, mdps, g_observed, options, g_learner, g_observer.weights, &r.summary));
  for (std::size_t i = 0; i < kWidth; ++i) {
    g_observer.profile[i] = g_equilibria[static_cast<std::size_t>(r.summary.equilibrium) * kWidth + i];
  }
  for (std::size_t e = 0; e < static_cast<std::size_t>(r.equilibria); ++e) r.omega[e] = g_learner.best_omega[e];
  return true;
}

/// The same patrollers learned again, by multi-agent Hidden Data EM with Blocked Gibbs and the
/// equilibrium a latent variable of its E-step, in the region mIRL*+Int used: what
/// `irl patrol --method mhdem-int` learns. A hidden step may be any state the observer does not see.
bool LearnByHiddenDataEm(const InteractionModel& model, std::span<const MdpView> mdps, Report& r) {
  g_learner_memory.arena().Reset();
  IRL_FIRMWARE_STEP(r, "hidden data em memory",
                    g_hidden_data_em.Create(g_learner_memory.arena(), kAgentSizes, kHiddenDataEmCapacity));
  for (std::size_t k = 0; k < kWidth * kStates; ++k) g_hidden_candidates[k] = g_observed_states[k] != 0 ? 0 : 1;
  MultiHiddenDataEmOptions options;
  options.e_step = JointEStep::kGibbs;
  options.gibbs.sampler = JointSampler::kBlocked;
  options.gibbs.seed = PatrolStreamSeed(kSeed, kPatrolStreamLearner);
  options.max_iterations = kPatrolHiddenDataEmIterations;
  options.m_step.l2 = kPatrolHiddenDataEmL2;
  options.equilibria = std::span<const std::int32_t>(g_equilibria, static_cast<std::size_t>(r.equilibria) * kWidth);
  options.hidden_candidates = g_hidden_candidates;
  IRL_FIRMWARE_STEP(r, "mhdem-int",
                    SolveMultiHiddenDataEm(model, mdps, g_observed, options, g_hidden_data_em, g_hdem_weights, &r.hdem));
  for (std::size_t i = 0; i < kWidth; ++i) {
    r.hdem_profile[i] = g_equilibria[static_cast<std::size_t>(r.hdem.equilibrium) * kWidth + i];
  }
  return true;
}

/// Predict and plan, as the observer of RunPatrolAttempt does at its first decision: each
/// patroller by the optimal policy of its learned weights and the equilibrium of the largest
/// omega, projected from its last sighting; the plan's start as PatrolStartRule::kBestValue
/// takes it when the computing is not charged (`irl patrol --no-clock`).
bool PredictAndPlan(const InteractionModel& model, std::span<const MdpView> mdps, Report& r) {
  PatrolObserverWorkspace& w = g_observer;
  IRL_FIRMWARE_STEP(r, "prediction", PreparePatrolPredictions(mdps, w));
  r.now = kPatrolLogSteps;
  for (std::int32_t i = 0; i < kAgents; ++i) r.sightings[i] = LastPatrolSighting(g_observed, i, r.now);
  const JointAgents predicted{mdps, w.samplers, w.profile};
  PatrolForecast forecast{kMap.cells, kHorizon, 0, w.seen, g_positions};
  Rng rng(PatrolStreamSeed(kSeed, kPatrolStreamObserver));
  IRL_FIRMWARE_STEP(r, "forecast",
                    ForecastPatrol(model, predicted, true, kViews, r.sightings, r.now, kForecastRollouts, rng, forecast));
  PatrolPlan plan{kMap.cells, kHorizon, w.plan_values, w.plan_moves, w.plan_leave, w.plan_leave_moves};
  IRL_FIRMWARE_STEP(r, "plan", PlanPatrolPenetration(kMap, forecast, PatrolPlanOptions{}, plan));
  r.start_value = plan.Value(0, kMap.start);
  if (r.start_value > 0.0) {
    for (std::int32_t k = 0; k < kHorizon && r.start_step < 0; ++k) {
      if (plan.Move(k, kMap.start) != 0) r.start_step = r.now + k;
    }
  }
  return true;
}

/// The patrollers' transition function learned from the log (chapter 5, LearnPatrolDynamics):
/// the observed success rates of the state-actions seen with their next state, pooled by
/// feature set, give the features' success probabilities by the exact program (section 5.2.2),
/// and the unintended outcomes choose the error model (Eq. 5.5). Both patrollers share one
/// model, as `irl patrol --method mirl-star-t-int --shared-transitions` learns it.
bool LearnDynamics(Report& r) {
  IRL_FIRMWARE_STEP(r, "transition features", BuildPatrolTransitionModel(g_transition_model));
  PatrolDynamicsEstimate estimate;
  IRL_FIRMWARE_STEP(r, "transition learning",
                    LearnPatrolDynamics(g_transition_model, g_observed, g_constraints, g_dynamics_memory.arena(),
                                        g_state_xy, g_feature_probabilities, &estimate));
  r.transitions = estimate.counts;
  r.feature_solve = estimate.solve;
  r.error_model = estimate.error_model;
  return true;
}

// ---- The report --------------------------------------------------------------------------------------

/// `  "name": [[agent 0's], [agent 1's]],` of a learner's weights.
void PrintWeights(const char* name, std::span<const double> weights, bool bits) {
  Line line = Member(name);
  line.Append('[');
  for (std::size_t i = 0; i < kWidth; ++i) {
    if (i > 0) line.Append(", ");
    AppendArray(line, weights.subspan(i * kFeatures, kFeatures), bits);
  }
  line.Append("],");
  Emit(line);
}

/// `  "name": [...],` of one array.
void PrintArray(const char* name, std::span<const double> values, bool bits) {
  Line line = Member(name);
  AppendArray(line, values, bits);
  line.Append(',');
  Emit(line);
}

void PrintReport(const Report& r) {
  Line open;
  open.Append('{');
  Emit(open);
  Line line = Member("program");
  AppendQuoted(line, "irl_patrol_onboard");
  line.Append(',');
  Emit(line);
  line = Member("status");
  AppendQuoted(line, StatusMessage(r.status));
  line.Append(',');
  Emit(line);
  if (r.status != Status::kOk) {
    line = Member("failed_step");
    AppendQuoted(line, r.failed_step);
    line.Append(',');
    Emit(line);
  } else {
    line = Member("log");
    line.Append("{\"seed\": ").AppendUnsigned(kSeed).Append(", \"observability\": ");
    AppendNumber(line, kObservability);
    line.Append(", \"agents\": ").AppendInt(kAgents).Append(", \"steps\": ").AppendInt(kPatrolLogSteps);
    line.Append(", \"observed_steps\": ").AppendInt(r.observed_steps).Append("},");
    Emit(line);
    line = Member("method");
    AppendQuoted(line, "mirl-star-int");
    line.Append(',');
    Emit(line);
    line = Member("search");
    line.Append("{\"iterations\": ").AppendInt(r.summary.optimizer.iterations);
    line.Append(", \"evaluations\": ").AppendInt(r.summary.optimizer.evaluations);
    line.Append(", \"termination\": ");
    AppendQuoted(line, TerminationName(r.summary.optimizer.termination));
    line.Append(", \"objective\": ");
    AppendNumber(line, r.summary.objective);
    line.Append("},");
    Emit(line);
    PrintWeights("weights", g_observer.weights, false);
    PrintWeights("weights_bits", g_observer.weights, true);
    line = Member("equilibrium");
    line.Append('[').AppendInt(g_observer.profile[0]).Append(", ").AppendInt(g_observer.profile[1]).Append("],");
    Emit(line);
    const std::span<const double> omega = std::span<const double>(r.omega).first(static_cast<std::size_t>(r.equilibria));
    PrintArray("omega", omega, false);
    PrintArray("omega_bits", omega, true);
    line = Member("sightings");
    line.Append('[');
    for (std::size_t i = 0; i < kWidth; ++i) {
      line.Append(i == 0 ? "" : ", ").Append("{\"step\": ").AppendInt(r.sightings[i].step);
      line.Append(", \"state\": ").AppendInt(r.sightings[i].state).Append('}');
    }
    line.Append("],");
    Emit(line);
    line = Member("forecast_from_step");
    line.AppendInt(r.now).Append(',');
    Emit(line);
    line = Member("predicted_states");
    line.Append('[');
    for (std::size_t i = 0; i < kWidth; ++i) {
      line.Append(i == 0 ? "[" : ", [");
      for (std::size_t k = 0; k <= static_cast<std::size_t>(kHorizon); ++k) {
        if (k > 0) line.Append(", ");
        line.AppendInt(g_positions[i * (kHorizon + 1) + k]);
      }
      line.Append(']');
    }
    line.Append("],");
    Emit(line);
    line = Member("start_value");
    AppendNumber(line, r.start_value);
    line.Append(',');
    Emit(line);
    line = Member("start_step");
    if (r.start_step >= 0) {
      line.AppendInt(r.start_step);
    } else {
      line.Append("null");
    }
    line.Append(',');
    Emit(line);
    line = Member("transitions");
    line.Append("{\"observed\": ").AppendInt(r.transitions.transitions);
    line.Append(", \"intended\": ").AppendInt(r.transitions.successes);
    line.Append(", \"constraints\": ").AppendInt(r.transitions.constraints);
    line.Append(", \"residual\": ");
    AppendNumber(line, r.feature_solve.constraint_residual);
    line.Append(", \"error_model\": ");
    AppendQuoted(line, ErrorModelName(r.error_model.best));
    line.Append("},");
    Emit(line);
    PrintArray("feature_probabilities", g_feature_probabilities, false);
    PrintArray("feature_probabilities_bits", g_feature_probabilities, true);
    line = Member("hidden_data_em");
    line.Append("{\"method\": ");
    AppendQuoted(line, "mhdem-int");
    line.Append(", \"sampler\": ");
    AppendQuoted(line, "blocked");
    line.Append(", \"iterations\": ").AppendInt(r.hdem.iterations);
    line.Append(", \"termination\": ");
    AppendQuoted(line, TerminationName(r.hdem.termination));
    line.Append(", \"draws\": ").AppendInt(r.hdem.draws).Append("},");
    Emit(line);
    PrintWeights("hidden_data_em_weights", g_hdem_weights, false);
    PrintWeights("hidden_data_em_weights_bits", g_hdem_weights, true);
    line = Member("hidden_data_em_equilibrium");
    line.Append('[').AppendInt(r.hdem_profile[0]).Append(", ").AppendInt(r.hdem_profile[1]).Append("],");
    Emit(line);
    const std::span<const double> posterior =
        std::span<const double>(g_hidden_data_em.posterior).first(static_cast<std::size_t>(r.equilibria));
    PrintArray("hidden_data_em_posterior", posterior, false);
    PrintArray("hidden_data_em_posterior_bits", posterior, true);
  }
  line = Member("target");
  line.Append("{\"name\": ");
  AppendQuoted(line, TargetName());
  line.Append(", \"learn_ns\": ").AppendUnsigned(r.learn_ns);
  line.Append(", \"predict_and_plan_ns\": ").AppendUnsigned(r.predict_ns);
  line.Append(", \"dynamics_ns\": ").AppendUnsigned(r.dynamics_ns);
  line.Append(", \"hidden_data_em_ns\": ").AppendUnsigned(r.hdem_ns);
  line.Append(", \"cycle_counter\": ");
  if (platform::HasCycleCounter()) {
    line.Append("{\"learn\": ").AppendUnsigned(r.cycles[0]).Append(", \"predict_and_plan\": ").AppendUnsigned(r.cycles[1]);
    line.Append(", \"dynamics\": ").AppendUnsigned(r.cycles[2]).Append(", \"hidden_data_em\": ").AppendUnsigned(r.cycles[3]);
    line.Append('}');
  } else {
    line.Append("null");
  }
#if defined(IRL_FIRMWARE_PAINT_STACK)
  line.Append(", \"stack_bytes\": ").AppendUnsigned(StackHighWater());
#endif
  line.Append(", \"workspace_bytes\": ").AppendUnsigned(kLearnerBytes + kObserverBytes + kDynamicsBytes).Append('}');
  Emit(line);
  Line close;
  close.Append('}');
  Emit(close);
}

bool Run(Report& r) {
  const MdpView mdp = kModel.view();
  const std::array<MdpView, kWidth> mdps{mdp, mdp};
  const InteractionModel model = g_game.model(kAgents);
  IRL_FIRMWARE_STEP(r, "observer memory",
                    g_observer.Create(g_observer_memory.arena(), kSizes, kAgents, kMap, kHorizon));
  if (!LoadObservations(r)) return false;
  // Each part timed by the clock and, where there is one, the cycle counter.
  std::uint64_t ns = platform::NowNanoseconds();
  std::uint64_t cycles = platform::NowCycles();
  auto lap = [&](std::uint64_t& ns_out, std::size_t part) {
    const std::uint64_t ns_now = platform::NowNanoseconds();
    const std::uint64_t cycles_now = platform::NowCycles();
    ns_out = ns_now - ns;
    r.cycles[part] = cycles_now - cycles;
    ns = ns_now;
    cycles = cycles_now;
  };
  const bool learned = Learn(model, mdps, r);
  lap(r.learn_ns, 0);
  if (!learned) return false;
  const bool planned = PredictAndPlan(model, mdps, r);
  lap(r.predict_ns, 1);
  if (!planned) return false;
  const bool dynamics = LearnDynamics(r);
  lap(r.dynamics_ns, 2);
  if (!dynamics) return false;
  const bool relearned = LearnByHiddenDataEm(model, mdps, r);
  lap(r.hdem_ns, 3);
  return relearned;
}

}  // namespace

int RunPatrolOnboard() {
#if defined(IRL_FIRMWARE_PAINT_STACK)
  PaintStack();
#endif
  Report report;
  const bool ok = Run(report);
  PrintReport(report);
  return ok && !g_truncated ? 0 : 1;
}

}  // namespace irl::firmware
