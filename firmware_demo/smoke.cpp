#include "smoke.hpp"

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <span>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
#include "irl/platform/clock.hpp"
#include "irl/platform/output.hpp"

namespace irl::firmware {

namespace {

// Problem size: small enough for a microcontroller's RAM, large enough that every code path
// (several successors, inapplicable slots, ties broken by order) is exercised.
constexpr std::int32_t kStates = 12;
constexpr std::int32_t kActions = 4;
constexpr std::int32_t kSuccessors = 3;
constexpr std::int32_t kFeatures = 4;
constexpr MdpSizes kSizes{kStates, kActions, kSuccessors, kFeatures};
constexpr std::size_t kRows = kSizes.rows();
constexpr auto kStateCount = static_cast<std::size_t>(kStates);

constexpr int kHorizon = 6;
constexpr int kTrajectories = 4;
constexpr int kTrajectoryLength = 8;
constexpr int kRollouts = 64;
constexpr int kSamplerDraws = 16;
constexpr int kRngDraws = 4;

constexpr std::uint64_t kRngSeed = 1;
constexpr std::uint64_t kMdpSeed = 20'240'607;
constexpr std::uint64_t kDemonstrationSeed = 2;
constexpr std::uint64_t kProjectionSeed = 3;
constexpr std::uint64_t kSamplerSeed = 4;

/// Long enough never to expire on either target; it makes every solver read the platform clock.
constexpr double kSolveSeconds = 60.0;

/// Every workspace of the run, sized at compile time from the workspaces' own Bytes().
constexpr std::size_t kArenaBytes =
    ValueIterationWorkspace::Bytes(kStates) +
    SoftValueIterationWorkspace::Bytes(kStates, kActions) +
    PolicyEvaluationWorkspace::Bytes(kStates) + VisitationWorkspace::Bytes(kStates) +
    SamplingWorkspace::Bytes(kSizes) + MetricsWorkspace::Bytes(kStates, kActions);

using Mdp = FixedMdp<kStates, kActions, kSuccessors, kFeatures>;
using Demonstrations = FixedTrajectories<kTrajectories, kTrajectories * kTrajectoryLength>;
using Line = TextBuffer<128>;

// All state is static, as on the robot: the stack holds only small locals.
Mdp g_mdp;
Demonstrations g_demonstrations;
FixedArena<kArenaBytes> g_arena;
double g_weights[kFeatures];
double g_reward[kRows];
double g_values[kStateCount];
std::int32_t g_policy[kStateCount];
double g_soft_values[kStateCount];
double g_soft_policy[kRows];
double g_evaluated[kStateCount];
double g_discounted_visitation[kStateCount];
double g_horizon_visitation[kStateCount];
double g_per_step[kHorizon * kStateCount];
double g_feature_counts[kFeatures];
double g_occupancy[kHorizon * kStateCount];
double g_learned_weights[kFeatures];
double g_learned_reward[kRows];
double g_learned_values[kStateCount];
std::int32_t g_learned_policy[kStateCount];
DiscreteSampler<kStates> g_sampler;
bool g_truncated = false;

// Dynamic initialisation: the value depends on a volatile read, so it must be computed by a
// constructor in .init_array before main, and with the FPU already enabled.
volatile std::uint32_t g_init_probe = 0x2545F491u;
volatile double g_init_exponent = 0.75;
std::uint32_t MixInitProbe() {
  std::uint32_t x = g_init_probe;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  return x;
}
const std::uint32_t g_constructed_value = MixInitProbe();
const double g_constructed_exp = Exp(g_init_exponent);

void Emit(Line& line) {
  line.Append('\n');
  g_truncated = g_truncated || line.truncated();
  platform::WriteText(line.c_str());
}

/// Starts a line "label" followed by [i] for each index given.
Line Label(const char* label, std::initializer_list<std::size_t> indices = {}) {
  Line line;
  line.Append(label);
  for (const std::size_t i : indices) line.Append('[').AppendUnsigned(i).Append(']');
  line.Append(": ");
  return line;
}

void PrintBits(const char* label, double value, std::initializer_list<std::size_t> indices = {}) {
  Line line = Label(label, indices);
  line.AppendHexBits(value);
  Emit(line);
}

void PrintInt(const char* label, std::int64_t value, std::initializer_list<std::size_t> indices = {}) {
  Line line = Label(label, indices);
  line.AppendInt(value);
  Emit(line);
}

void PrintText(const char* label, const char* text) {
  Line line = Label(label);
  line.Append(text);
  Emit(line);
}

void PrintStates(const char* label, std::span<const double> values) {
  for (std::size_t s = 0; s < values.size(); ++s) PrintBits(label, values[s], {s});
}

void PrintStateActions(const char* label, std::span<const double> values) {
  const auto actions = static_cast<std::size_t>(kActions);
  for (std::size_t row = 0; row < values.size(); ++row) {
    PrintBits(label, values[row], {row / actions, row % actions});
  }
}

void PrintPerStep(const char* label, std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    PrintBits(label, values[i], {i / kStateCount, i % kStateCount});
  }
}

/// Prints "label.status: message"; true iff the status is kOk. A failure also prints the line
/// that makes the run fail.
bool Check(const char* label, Status status) {
  Line line;
  line.Append(label).Append(".status: ").Append(StatusMessage(status));
  Emit(line);
  if (status == Status::kOk) return true;
  Line failed;
  failed.Append("smoke: FAILED at ").Append(label).Append(": ").Append(StatusMessage(status));
  Emit(failed);
  return false;
}

void PrintSummary(const char* label, int iterations, double final_change, Termination termination) {
  Line line = Label(label);
  line.Append("iterations=").AppendInt(iterations).Append(" final_change=");
  line.AppendHexBits(final_change).Append(" termination=").Append(TerminationName(termination));
  Emit(line);
}

void PrintStartUp() {
  PrintInt("startup.constructed_value", g_constructed_value);
  PrintBits("startup.constructed_exp", g_constructed_exp);
}

void PrintRandomAndMath() {
  Rng rng(kRngSeed);
  for (std::size_t i = 0; i < kRngDraws; ++i) PrintInt("rng.u32", rng.NextU32(), {i});
  for (std::size_t i = 0; i < kRngDraws; ++i) PrintInt("rng.below_10", rng.UniformBelow(10), {i});
  for (std::size_t i = 0; i < kRngDraws; ++i) PrintBits("rng.double", rng.NextDouble(), {i});
  // Arguments spread over the ranges the solvers use, the subnormal range included.
  constexpr double kExpArguments[] = {1.0, -0.5, 10.0, 1e-3, 700.0, -740.0};
  constexpr double kLogArguments[] = {2.0, 0.1, 1e-310, 12345.678, 0.9999999999};
  for (std::size_t i = 0; i < std::size(kExpArguments); ++i) {
    PrintBits("math.exp", Exp(kExpArguments[i]), {i});
  }
  for (std::size_t i = 0; i < std::size(kLogArguments); ++i) {
    PrintBits("math.log", Log(kLogArguments[i]), {i});
  }
  constexpr double kLogSumExpArguments[] = {-1.5, 0.25, 3.0, -1000.0};
  PrintBits("math.log_sum_exp", LogSumExp(kLogSumExpArguments));
}

bool GenerateModel() {
  RandomMdpOptions options;
  options.states = kStates;
  options.actions = kActions;
  options.min_successors = 1;
  options.max_successors = kSuccessors;
  options.features = kFeatures;
  options.feature_density = 0.5;
  options.discount = 0.9;
  Rng rng(kMdpSeed);
  if (!Check("mdp.generate", GenerateRandomMdp(options, rng, g_mdp, g_weights))) return false;
  if (!Check("mdp.validate", ValidateMdp(g_mdp.view()))) return false;
  const MdpView mdp = g_mdp.view();
  for (std::size_t f = 0; f < std::size(g_weights); ++f) PrintBits("mdp.weight", g_weights[f], {f});
  for (std::int32_t s = 0; s < kStates; ++s) {
    for (std::int32_t a = 0; a < kActions; ++a) {
      const auto su = static_cast<std::size_t>(s);
      const auto au = static_cast<std::size_t>(a);
      PrintInt("mdp.successors", mdp.SuccessorCount(s, a), {su, au});
      for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
        const auto ku = static_cast<std::size_t>(k);
        PrintInt("mdp.next", mdp.Next(s, a, k), {su, au, ku});
        PrintBits("mdp.probability", mdp.Probability(s, a, k), {su, au, ku});
      }
      for (std::int32_t f = 0; f < kFeatures; ++f) {
        PrintBits("mdp.feature", mdp.Feature(s, a, f), {su, au, static_cast<std::size_t>(f)});
      }
    }
  }
  if (!Check("reward", ComputeReward(mdp, g_weights, g_reward))) return false;
  PrintStateActions("reward", g_reward);
  return true;
}

bool RunSolvers() {
  const MdpView mdp = g_mdp.view();
  Arena& arena = g_arena.arena();

  ValueIterationWorkspace vi_workspace;
  if (!Check("vi.workspace", vi_workspace.Create(arena, kStates))) return false;
  ValueIterationOptions vi_options;
  vi_options.deadline = platform::DeadlineAfterSeconds(kSolveSeconds);
  ValueIterationSummary vi_summary;
  if (!Check("vi", SolveValueIteration(mdp, g_reward, vi_options, vi_workspace, g_values, g_policy,
                                       &vi_summary))) {
    return false;
  }
  PrintSummary("vi.summary", vi_summary.iterations, vi_summary.final_change, vi_summary.termination);
  PrintStates("vi.value", g_values);
  for (std::size_t s = 0; s < kStateCount; ++s) PrintInt("vi.policy", g_policy[s], {s});

  SoftValueIterationWorkspace soft_workspace;
  if (!Check("soft_vi.workspace", soft_workspace.Create(arena, kStates, kActions))) return false;
  SoftValueIterationOptions soft_options;
  soft_options.deadline = platform::DeadlineAfterSeconds(kSolveSeconds);
  SoftValueIterationSummary soft_summary;
  if (!Check("soft_vi", SolveSoftValueIteration(mdp, g_reward, soft_options, soft_workspace,
                                                g_soft_values, g_soft_policy, &soft_summary))) {
    return false;
  }
  PrintSummary("soft_vi.summary", soft_summary.iterations, soft_summary.final_change,
               soft_summary.termination);
  PrintStates("soft_vi.value", g_soft_values);
  PrintStateActions("soft_vi.policy", g_soft_policy);

  PolicyEvaluationWorkspace evaluation_workspace;
  if (!Check("evaluate.workspace", evaluation_workspace.Create(arena, kStates))) return false;
  if (!Check("evaluate.deterministic",
             EvaluatePolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy),
                            evaluation_workspace, g_evaluated))) {
    return false;
  }
  PrintStates("evaluate.deterministic.value", g_evaluated);
  if (!Check("evaluate.stochastic",
             EvaluatePolicy(mdp, g_reward, std::span<const double>(g_soft_policy),
                            evaluation_workspace, g_evaluated))) {
    return false;
  }
  PrintStates("evaluate.stochastic.value", g_evaluated);

  VisitationWorkspace visitation_workspace;
  if (!Check("visitation.workspace", visitation_workspace.Create(arena, kStates))) return false;
  VisitationOptions visitation_options;
  visitation_options.deadline = platform::DeadlineAfterSeconds(kSolveSeconds);
  VisitationSummary visitation_summary;
  if (!Check("visitation.discounted",
             ComputeDiscountedVisitation(mdp, g_soft_policy, visitation_options, visitation_workspace,
                                         g_discounted_visitation, &visitation_summary))) {
    return false;
  }
  PrintSummary("visitation.discounted.summary", visitation_summary.iterations,
               visitation_summary.final_change, visitation_summary.termination);
  PrintStates("visitation.discounted", g_discounted_visitation);
  if (!Check("visitation.horizon",
             ComputeHorizonVisitation(mdp, g_soft_policy, kHorizon, {}, visitation_workspace,
                                      g_horizon_visitation, g_per_step))) {
    return false;
  }
  PrintStates("visitation.horizon.total", g_horizon_visitation);
  PrintPerStep("visitation.horizon.step", g_per_step);
  if (!Check("feature_counts", ExpectedFeatureCounts(mdp, g_soft_policy, g_discounted_visitation,
                                                     g_feature_counts))) {
    return false;
  }
  for (std::size_t f = 0; f < std::size(g_feature_counts); ++f) {
    PrintBits("feature_counts", g_feature_counts[f], {f});
  }
  return true;
}

bool RunSampling() {
  const MdpView mdp = g_mdp.view();
  Arena& arena = g_arena.arena();

  SamplingWorkspace sampling;
  if (!Check("sampling.workspace", sampling.Create(arena, kSizes))) return false;
  if (!Check("sampling.prepare", PrepareSampling(mdp, g_soft_policy, {}, sampling))) return false;
  for (std::size_t row = 0; row < kRows; ++row) {
    const auto actions = static_cast<std::size_t>(kActions);
    PrintInt("sampling.policy_threshold", sampling.policy[row], {row / actions, row % actions});
  }
  for (std::size_t s = 0; s < kStateCount; ++s) {
    PrintInt("sampling.initial_threshold", sampling.initial[s], {s});
  }

  Rng demonstration_rng(kDemonstrationSeed);
  g_demonstrations.Clear();
  if (!Check("sampling.trajectories",
             SampleTrajectories(mdp, sampling, kTrajectories, kTrajectoryLength, demonstration_rng,
                                g_demonstrations))) {
    return false;
  }
  for (std::int32_t i = 0; i < g_demonstrations.size(); ++i) {
    const std::span<const Step> steps = g_demonstrations.Trajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      Line line = Label("trajectory", {static_cast<std::size_t>(i), t});
      line.Append("state=").AppendInt(steps[t].state).Append(" action=").AppendInt(steps[t].action);
      Emit(line);
    }
  }

  Rng projection_rng(kProjectionSeed);
  if (!Check("projection", ProjectPolicyBySimulation(mdp, sampling, kHorizon, kRollouts,
                                                     projection_rng, g_occupancy))) {
    return false;
  }
  PrintPerStep("projection.occupancy", g_occupancy);

  if (!Check("sampler.set", g_sampler.Set(g_discounted_visitation))) return false;
  const std::span<const std::uint32_t> thresholds = g_sampler.thresholds();
  for (std::size_t i = 0; i < thresholds.size(); ++i) PrintInt("sampler.threshold", thresholds[i], {i});
  Rng sampler_rng(kSamplerSeed);
  for (std::size_t i = 0; i < kSamplerDraws; ++i) PrintInt("sampler.draw", g_sampler.Sample(sampler_rng), {i});
  return true;
}

void PrintMetrics(const char* label, const LearningMetrics& metrics) {
  Line line = Label(label);
  line.Append("ile=").AppendHexBits(metrics.ile).Append(" lba=").AppendHexBits(metrics.lba);
  Emit(line);
}

bool RunMetrics() {
  const MdpView mdp = g_mdp.view();
  Arena& arena = g_arena.arena();

  MetricsWorkspace metrics_workspace;
  if (!Check("metrics.workspace", metrics_workspace.Create(arena, kStates, kActions))) return false;
  LearningMetrics metrics;
  if (!Check("metrics.optimal", EvaluateLearnedPolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy),
                                                      metrics_workspace, &metrics))) {
    return false;
  }
  PrintMetrics("metrics.optimal", metrics);
  if (!Check("metrics.soft", EvaluateLearnedPolicy(mdp, g_reward, std::span<const double>(g_soft_policy),
                                                   metrics_workspace, &metrics))) {
    return false;
  }
  PrintMetrics("metrics.soft", metrics);

  // A "learned" reward that got the last weight's sign wrong: its greedy policy is scored
  // against the true reward.
  for (std::size_t f = 0; f < std::size(g_weights); ++f) g_learned_weights[f] = g_weights[f];
  g_learned_weights[kFeatures - 1] = -g_learned_weights[kFeatures - 1];
  if (!Check("learned.reward", ComputeReward(mdp, g_learned_weights, g_learned_reward))) return false;
  ValueIterationOptions options;
  if (!Check("learned.vi", SolveValueIteration(mdp, g_learned_reward, options,
                                               metrics_workspace.value_iteration, g_learned_values,
                                               g_learned_policy, nullptr))) {
    return false;
  }
  for (std::size_t s = 0; s < kStateCount; ++s) PrintInt("learned.policy", g_learned_policy[s], {s});
  if (!Check("metrics.learned",
             EvaluateLearnedPolicy(mdp, g_reward, std::span<const std::int32_t>(g_learned_policy),
                                   metrics_workspace, &metrics))) {
    return false;
  }
  PrintMetrics("metrics.learned", metrics);
  return true;
}

void PrintClockAndArena(std::uint64_t start_ns) {
  const std::uint64_t end_ns = platform::NowNanoseconds();
  PrintText("clock.monotonic", end_ns >= start_ns ? "yes" : "no");
  const Deadline expired = platform::DeadlineAfterSeconds(0.0);
  PrintText("clock.zero_deadline_expired", expired.Expired() ? "yes" : "no");
  const Deadline distant = platform::DeadlineAfterSeconds(kSolveSeconds);
  PrintText("clock.distant_deadline_expired", distant.Expired() ? "yes" : "no");
  const Arena& arena = g_arena.arena();
  PrintText("arena.fully_used", (arena.used() == kArenaBytes && !arena.failed()) ? "yes" : "no");
}

}  // namespace

int RunSmoke() {
  const std::uint64_t start_ns = platform::NowNanoseconds();
  PrintText("smoke", "begin");
  PrintStartUp();
  PrintRandomAndMath();
  if (!GenerateModel() || !RunSolvers() || !RunSampling() || !RunMetrics()) return 1;
  PrintClockAndArena(start_ns);
  if (g_truncated) {
    PrintText("smoke", "FAILED: a report line was truncated");
    return 1;
  }
  PrintText("smoke", "ok");
  return 0;
}

}  // namespace irl::firmware
