// Runs every core algorithm with the allocator trapped and fails if anything was allocated.
//
// malloc, calloc, realloc, free and every form of operator new are replaced for the whole
// program; while `g_trapping` is set, each call is counted and reported. The program is built
// with -fno-exceptions -fno-rtti and warnings as errors, like the core itself. Under
// AddressSanitizer the sanitizer owns malloc, so only operator new is trapped there.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <new>

#include "irl/irl.hpp"

namespace {
std::atomic<bool> g_trapping{false};
std::atomic<int> g_allocations{0};

void Note(const char* what) {
  if (g_trapping) {
    ++g_allocations;
    std::fputs(what, stderr);
    std::fputs(" called inside the trapped region\n", stderr);
  }
}
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  Note("malloc");
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  Note("calloc");
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  Note("realloc");
  return __libc_realloc(p, size);
}
void free(void* p) {
  Note("free");
  __libc_free(p);
}
}
#endif

void* operator new(std::size_t size) {
  Note("operator new");
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return operator new(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return operator new(size); }
void operator delete(void* p) noexcept {
  Note("operator delete");
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

namespace {

using Model = irl::FixedMdp<124, 4, 5, 16>;
constexpr int kStates = 124;
constexpr int kActions = 4;
constexpr int kHorizon = 12;
constexpr irl::MdpSizes kSizes{kStates, kActions, 5, 16};

constexpr int kLength = 20;
constexpr int kTrajectories = 20;
constexpr std::size_t kLearningBytes =
    irl::HiddenDataEmWorkspace::Bytes(kSizes, kLength, kTrajectories * kLength, 3) +
    irl::IrlStarWorkspace::Bytes(kSizes, kLength) + irl::DemonstrationStatistics::Bytes(kSizes, kLength) +
    irl::MaxEntWorkspace::Bytes(kSizes, kLength) + 64 * alignof(std::max_align_t);
constexpr std::size_t kArenaBytes =
    kLearningBytes + irl::ValueIterationWorkspace::Bytes(kStates) +
    irl::SoftValueIterationWorkspace::Bytes(kStates, kActions) +
    irl::PolicyEvaluationWorkspace::Bytes(kStates) + irl::VisitationWorkspace::Bytes(kStates) +
    irl::SamplingWorkspace::Bytes(kSizes) + irl::MetricsWorkspace::Bytes(kStates, kActions) +
    32 * alignof(std::max_align_t);

// Everything lives in static storage, set up before the trap is armed.
Model g_mdp;
irl::FixedArena<kArenaBytes> g_arena;
irl::FixedTrajectories<kTrajectories, kTrajectories * kLength> g_trajectories;
double g_weights[16];
double g_reward[kStates * kActions];
double g_values[kStates];
double g_exact[kStates];
double g_q[kStates * kActions];
double g_soft_policy[kStates * kActions];
double g_visitation[kStates];
double g_per_step[kStates * kHorizon];
double g_occupancy[kStates * kHorizon];
double g_counts[16];
std::int32_t g_policy[kStates];
std::int32_t g_horizon_policy[kStates * kHorizon];
std::uint8_t g_hidden[kStates];

int g_failures = 0;
int g_checks = 0;

void Check(bool ok, const char* what) {
  ++g_checks;
  if (!ok) {
    ++g_failures;
    std::fprintf(stderr, "FAILED: %s\n", what);
  }
}

// Transition learning (irl/dynamics): static storage, set up before the trap is armed.
constexpr int kTransitionFeatures = 4;
constexpr int kTransitionConstraints = 16;
constexpr std::size_t kDynamicsBytes =
    irl::ExactFeatureSolverWorkspace::Bytes(kTransitionFeatures, kTransitionConstraints) +
    irl::BernsteinFeatureSolverWorkspace::Bytes(kTransitionFeatures, kTransitionConstraints) +
    irl::DbnEmWorkspace::Bytes(kSizes, kLength) + 16 * alignof(std::max_align_t);
irl::FixedArena<kDynamicsBytes> g_dynamics_arena;
irl::TransitionFeatures<kStates, kActions> g_transition_features;
irl::FeatureConstraint g_feature_constraints[kTransitionConstraints];
double g_feature_probabilities[kTransitionFeatures];
double g_positions[2 * kStates];
double g_dbn_probabilities[kStates * kActions * 5];
Model g_learned_mdp;

void RunTransitionLearning() {
  using namespace irl;
  const MdpView mdp = g_mdp.view();
  // Intended outcome: each row's first successor; features: action a uses {a, 3}.
  Check(g_transition_features.Reset(kStates, kActions, kTransitionFeatures) == Status::kOk, "TransitionFeatures");
  for (int s = 0; s < kStates; ++s) {
    g_positions[2 * s] = s % 12;
    g_positions[2 * s + 1] = s / 12;
    for (int a = 0; a < kActions; ++a) {
      if (!mdp.IsApplicable(s, a)) continue;
      Check(g_transition_features.Set(s, a, mdp.Next(s, a, 0), FeatureBit(a % 3) | FeatureBit(3)) == Status::kOk,
            "TransitionFeatures::Set");
    }
  }
  ObservedTransitionCounts counts;
  Check(CountFeatureConstraints(g_transition_features, g_trajectories, g_feature_constraints, &counts) ==
            Status::kOk,
        "CountFeatureConstraints");
  const std::span<const FeatureConstraint> constraints(g_feature_constraints,
                                                       static_cast<std::size_t>(counts.constraints));
  Arena& arena = g_dynamics_arena.arena();
  arena.Reset();
  ExactFeatureSolverWorkspace exact;
  BernsteinFeatureSolverWorkspace bernstein;
  DbnEmWorkspace dbn;
  Check(exact.Create(arena, kTransitionFeatures, kTransitionConstraints) == Status::kOk, "ExactFeatureSolverWorkspace");
  Check(bernstein.Create(arena, kTransitionFeatures, kTransitionConstraints) == Status::kOk,
        "BernsteinFeatureSolverWorkspace");
  Check(dbn.Create(arena, kSizes, kLength) == Status::kOk, "DbnEmWorkspace");
  Check(SolveFeatureProbabilitiesExact(constraints, kTransitionFeatures, {}, exact, g_feature_probabilities,
                                       nullptr) == Status::kOk,
        "SolveFeatureProbabilitiesExact");
  Check(SolveFeatureProbabilitiesBernstein(constraints, kTransitionFeatures, {}, bernstein, g_feature_probabilities,
                                           nullptr) == Status::kOk,
        "SolveFeatureProbabilitiesBernstein");
  const StatePositions positions{g_positions, 1.0};
  ErrorModelSelection selection;
  Check(ChooseErrorModel(g_transition_features, g_trajectories, positions, &selection) == Status::kOk,
        "ChooseErrorModel");
  Check(BuildTransitionFunction(mdp, g_transition_features, g_feature_probabilities, ErrorModel::kOtherActions,
                                positions, 5, g_learned_mdp) == Status::kOk &&
            ValidateMdp(g_learned_mdp.view()) == Status::kOk,
        "BuildTransitionFunction");
  DbnEmOptions dbn_options;
  dbn_options.max_iterations = 5;
  Check(LearnTransitionsDbnEm(mdp, g_trajectories, {}, g_hidden, dbn_options, dbn, g_dbn_probabilities, nullptr) ==
            Status::kOk,
        "LearnTransitionsDbnEm");
  Check(CopyMdpWithProbabilities(mdp, g_dbn_probabilities, g_learned_mdp) == Status::kOk, "CopyMdpWithProbabilities");
}

void RunEveryAlgorithm() {
  using namespace irl;
  Rng rng(2024);
  RandomMdpOptions options;
  options.states = kStates;
  options.actions = kActions;
  options.min_successors = 2;
  options.max_successors = 5;
  options.features = 16;
  Check(GenerateRandomMdp(options, rng, g_mdp, g_weights) == Status::kOk, "GenerateRandomMdp");
  const MdpView mdp = g_mdp.view();
  Check(ValidateMdp(mdp) == Status::kOk, "ValidateMdp");
  Check(ComputeReward(mdp, g_weights, g_reward) == Status::kOk, "ComputeReward");

  Arena& arena = g_arena.arena();
  arena.Reset();
  ValueIterationWorkspace vi;
  SoftValueIterationWorkspace svi;
  PolicyEvaluationWorkspace pe;
  VisitationWorkspace vis;
  SamplingWorkspace sampling;
  MetricsWorkspace metrics;
  Check(vi.Create(arena, kStates) == Status::kOk, "ValueIterationWorkspace");
  Check(svi.Create(arena, kStates, kActions) == Status::kOk, "SoftValueIterationWorkspace");
  Check(pe.Create(arena, kStates) == Status::kOk, "PolicyEvaluationWorkspace");
  Check(vis.Create(arena, kStates) == Status::kOk, "VisitationWorkspace");
  Check(sampling.Create(arena, kSizes) == Status::kOk, "SamplingWorkspace");
  Check(metrics.Create(arena, kStates, kActions) == Status::kOk, "MetricsWorkspace");

  ValueIterationSummary vs;
  Check(SolveValueIteration(mdp, g_reward, {}, vi, g_values, g_policy, &vs) == Status::kOk &&
            vs.termination == Termination::kConverged,
        "SolveValueIteration");
  Check(SolveFiniteHorizonValueIteration(mdp, g_reward, kHorizon, vi, g_exact, g_horizon_policy) ==
            Status::kOk,
        "SolveFiniteHorizonValueIteration");
  SoftValueIterationSummary ss;
  Check(SolveSoftValueIteration(mdp, g_reward, {}, svi, g_exact, g_soft_policy, &ss) == Status::kOk,
        "SolveSoftValueIteration");
  Check(EvaluatePolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy), pe, g_exact) == Status::kOk,
        "EvaluatePolicy (deterministic)");
  Check(EvaluatePolicy(mdp, g_reward, std::span<const double>(g_soft_policy), pe, g_exact) == Status::kOk,
        "EvaluatePolicy (stochastic)");
  Check(ComputeQValues(mdp, g_reward, g_values, g_q) == Status::kOk, "ComputeQValues");
  Check(ComputeDiscountedVisitation(mdp, g_soft_policy, {}, vis, g_visitation, nullptr) == Status::kOk,
        "ComputeDiscountedVisitation");
  Check(ComputeHorizonVisitation(mdp, g_soft_policy, kHorizon, {}, vis, g_visitation, g_per_step) ==
            Status::kOk,
        "ComputeHorizonVisitation");
  Check(ExpectedFeatureCounts(mdp, g_soft_policy, g_visitation, g_counts) == Status::kOk,
        "ExpectedFeatureCounts");
  Check(PrepareSampling(mdp, g_soft_policy, {}, sampling) == Status::kOk, "PrepareSampling");
  g_trajectories.Clear();
  Check(SampleTrajectories(mdp, sampling, kTrajectories, kLength, rng, g_trajectories) == Status::kOk,
        "SampleTrajectories");
  for (int s = 0; s < kStates; s += 3) g_hidden[s] = 1;
  Check(OccludeStates(g_hidden, g_trajectories) == Status::kOk, "OccludeStates");
  Check(ValidateTrajectories(mdp, g_trajectories) == Status::kOk, "ValidateTrajectories");
  Check(ProjectPolicyBySimulation(mdp, sampling, kHorizon, 200, rng, g_occupancy) == Status::kOk,
        "ProjectPolicyBySimulation");
  LearningMetrics m;
  Check(EvaluateLearnedPolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy), metrics, &m) ==
                Status::kOk &&
            m.ile == 0.0,
        "EvaluateLearnedPolicy (deterministic)");
  Check(EvaluateLearnedPolicy(mdp, g_reward, std::span<const double>(g_soft_policy), metrics, &m) ==
            Status::kOk,
        "EvaluateLearnedPolicy (stochastic)");
  DiscreteSampler<8> sampler;
  const double w[4] = {0.1, 0.2, 0.3, 0.4};
  Check(sampler.Set(w) == Status::kOk, "DiscreteSampler::Set");
  int draws = 0;
  for (int i = 0; i < 1000; ++i) draws += sampler.Sample(rng);
  Check(draws > 0, "DiscreteSampler::Sample");
  // Learners on the occluded demonstrations.
  HiddenDataEmWorkspace em;
  IrlStarWorkspace star;
  DemonstrationStatistics stats;
  MaxEntWorkspace maxent;
  Check(em.Create(arena, kSizes, kLength, kTrajectories * kLength, 3) == Status::kOk, "HiddenDataEmWorkspace");
  Check(star.Create(arena, kSizes, kLength) == Status::kOk, "IrlStarWorkspace");
  Check(stats.Create(arena, kSizes, kLength) == Status::kOk, "DemonstrationStatistics");
  Check(maxent.Create(arena, kSizes, kLength) == Status::kOk, "MaxEntWorkspace");
  Check(ComputeDemonstrationStatistics(mdp, g_trajectories, HiddenSteps::kDropHidden, 1.0, stats) == Status::kOk,
        "ComputeDemonstrationStatistics");
  MaxEntOptions maxent_options;
  maxent_options.optimizer.max_iterations = 20;
  double theta[16] = {};
  Check(SolveMaxEnt(mdp, stats, maxent_options, maxent, theta, nullptr) == Status::kOk, "SolveMaxEnt");
  maxent_options.method = MaxEntOptimizer::kLbfgs;
  maxent_options.lbfgs.max_iterations = 20;
  Check(SolveMaxEnt(mdp, stats, maxent_options, maxent, theta, nullptr) == Status::kOk, "SolveMaxEnt (L-BFGS)");
  maxent_options.policy = MaxEntPolicy::kStationary;
  Check(ComputeDemonstrationStatistics(mdp, g_trajectories, HiddenSteps::kDropHidden, mdp.discount, stats) ==
            Status::kOk,
        "ComputeDemonstrationStatistics (discounted)");
  Check(SolveMaxEnt(mdp, stats, maxent_options, maxent, theta, nullptr) == Status::kOk, "SolveMaxEnt (stationary)");
  for (const MaxEntPolicy form : {MaxEntPolicy::kTimeIndexed, MaxEntPolicy::kStationary}) {
    HiddenDataEmOptions em_options;
    em_options.m_step.policy = form;
    em_options.max_iterations = 2;
    em_options.m_step.lbfgs.max_iterations = 10;
    em_options.hidden_candidates = g_hidden;
    Check(SolveHiddenDataEm(mdp, g_trajectories, em_options, em, theta, nullptr) == Status::kOk,
          "SolveHiddenDataEm (either form, L-BFGS M-step)");
  }
  for (const EStepMethod method : {EStepMethod::kForwardBackward, EStepMethod::kGibbs, EStepMethod::kBlockedGibbs,
                                   EStepMethod::kMultiStepBlockedGibbs}) {
    HiddenDataEmOptions em_options;
    em_options.m_step.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
    em_options.e_step = method;
    em_options.max_iterations = 2;
    em_options.restarts = 2;
    em_options.m_step.optimizer.max_iterations = 10;
    em_options.gibbs.max_samples = 30;
    em_options.gibbs.max_chains = 2;
    em_options.hidden_candidates = g_hidden;
    Check(SolveHiddenDataEm(mdp, g_trajectories, em_options, em, theta, nullptr) == Status::kOk, "SolveHiddenDataEm");
  }
  for (const MStepMethod m_step : {MStepMethod::kSgd, MStepMethod::kSgdApprox, MStepMethod::kSgdEmpirical}) {
    for (const SgdPolicy policy : {SgdPolicy::kTimeIndexed, SgdPolicy::kStationary}) {
      HiddenDataEmOptions em_options;
      em_options.m_step_method = m_step;
      em_options.max_iterations = 2;
      em_options.stochastic.iterations = 50;
      em_options.stochastic.policy = policy;
      em_options.stochastic.visitation = SgdVisitation::kRecursive;
      em_options.hidden_candidates = g_hidden;
      Check(SolveHiddenDataEm(mdp, g_trajectories, em_options, em, theta, nullptr) == Status::kOk,
            "SolveHiddenDataEm (stochastic M-step)");
    }
  }
  IrlStarOptions star_options;
  star_options.optimizer.max_evaluations = 40;
  Check(SolveIrlStar(mdp, g_trajectories, star_options, star, theta, nullptr) == Status::kOk, "SolveIrlStar");
  TextBuffer<128> text;
  text.Append("v0=").AppendHexBits(g_values[0]).Append(' ').AppendFixed(g_values[0], 6).AppendInt(-3);
  Check(!text.truncated(), "TextBuffer");
  RunTransitionLearning();
}

}  // namespace

int main() {
  // A first call outside the trap, so that lazily initialised library state is not counted.
  g_trapping = false;
  RunEveryAlgorithm();
  g_failures = 0;
  g_checks = 0;
  g_allocations = 0;
  g_trapping = true;
  RunEveryAlgorithm();
  g_trapping = false;
  const int allocations = g_allocations;
  std::printf("allocations inside the trapped region: %d\n", allocations);
  Check(allocations == 0, "no allocation");
  std::printf("%d passed, %d failed\n", g_checks - g_failures, g_failures);
  return g_failures == 0 ? 0 : 1;
}
