// Runs the core's and the domains' entry points with the allocator trapped and fails if anything
// was allocated.
//
// Usage: core_no_allocation_test <group>. ctest runs each group in a process of its own, and the
// trap is armed on the first line of main, before any entry point has been called: an allocation
// made on a first call (lazily initialised state, a table built once) is counted like any other.
// Every setup step (the random MDP, the sampled demonstrations, the workspaces) runs inside the
// trap as well.
//
// Replaced for the whole program: malloc, calloc, realloc, free, aligned_alloc, posix_memalign,
// memalign, valloc, pvalloc and every form of operator new and delete (plain, array, nothrow,
// sized, aligned, and their combinations). While the trap is armed each call is counted and its
// name recorded; nothing is printed until the trap is disarmed. Built with -fno-exceptions
// -fno-rtti and warnings as errors, like the core. Under AddressSanitizer the sanitizer owns the
// C allocator, so only operator new and delete are trapped there.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <atomic>
#include <new>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
#include "../multi/corridor.hpp"

namespace {
std::atomic<bool> g_trapping{false};
std::atomic<int> g_allocations{0};
constexpr int kMaxNoted = 128;
const char* g_noted[kMaxNoted] = {};

void Note(const char* what) {
  if (!g_trapping) return;
  const int k = g_allocations.fetch_add(1);
  if (k < kMaxNoted) g_noted[k] = what;
}
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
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
  if (p != nullptr) Note("free");
  __libc_free(p);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Note("aligned_alloc");
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  Note("memalign");
  return __libc_memalign(alignment, size);
}
void* valloc(std::size_t size) {
  Note("valloc");
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) {
  Note("pvalloc");
  return __libc_pvalloc(size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  Note("posix_memalign");
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif

namespace {
void* Allocate(const char* what, std::size_t size, std::size_t alignment) {
  Note(what);
  if (size == 0) size = 1;
  void* p = nullptr;
  if (alignment <= alignof(std::max_align_t)) {
    p = std::malloc(size);
  } else if (posix_memalign(&p, alignment, size) != 0) {
    p = nullptr;
  }
  if (p == nullptr) std::abort();
  return p;
}
void Release(const char* what, void* p) {
  if (p == nullptr) return;
  Note(what);
  std::free(p);
}
constexpr std::size_t kPlain = alignof(std::max_align_t);
std::size_t Align(std::align_val_t a) { return static_cast<std::size_t>(a); }
}  // namespace

void* operator new(std::size_t n) { return Allocate("operator new", n, kPlain); }
void* operator new[](std::size_t n) { return Allocate("operator new[]", n, kPlain); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return Allocate("operator new (nothrow)", n, kPlain); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return Allocate("operator new[] (nothrow)", n, kPlain);
}
void* operator new(std::size_t n, std::align_val_t a) { return Allocate("operator new (aligned)", n, Align(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return Allocate("operator new[] (aligned)", n, Align(a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return Allocate("operator new (aligned, nothrow)", n, Align(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return Allocate("operator new[] (aligned, nothrow)", n, Align(a));
}
void operator delete(void* p) noexcept { Release("operator delete", p); }
void operator delete[](void* p) noexcept { Release("operator delete[]", p); }
void operator delete(void* p, std::size_t) noexcept { Release("operator delete (sized)", p); }
void operator delete[](void* p, std::size_t) noexcept { Release("operator delete[] (sized)", p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { Release("operator delete (nothrow)", p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { Release("operator delete[] (nothrow)", p); }
void operator delete(void* p, std::align_val_t) noexcept { Release("operator delete (aligned)", p); }
void operator delete[](void* p, std::align_val_t) noexcept { Release("operator delete[] (aligned)", p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { Release("operator delete (sized, aligned)", p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  Release("operator delete[] (sized, aligned)", p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  Release("operator delete (aligned, nothrow)", p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  Release("operator delete[] (aligned, nothrow)", p);
}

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

// Everything lives in static storage; nothing here is constructed at run time beyond zeroing.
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
double g_theta[16];
std::int32_t g_policy[kStates];
std::int32_t g_horizon_policy[kStates * kHorizon];
std::uint8_t g_hidden[kStates];

int g_failures = 0;
int g_checks = 0;
const char* g_failed[kMaxNoted] = {};

void Check(bool ok, const char* what) {
  ++g_checks;
  if (!ok) {
    if (g_failures < kMaxNoted) g_failed[g_failures] = what;
    ++g_failures;
  }
}

struct Solved {
  irl::Arena* arena = nullptr;
  irl::SamplingWorkspace sampling;
};

// The random MDP (a domain), its optimal and soft policies, and occluded demonstrations sampled
// from the soft expert; the start of every group.
Solved Setup() {
  using namespace irl;
  Solved out;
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
  out.arena = &arena;
  ValueIterationWorkspace vi;
  SoftValueIterationWorkspace svi;
  Check(vi.Create(arena, kStates) == Status::kOk, "ValueIterationWorkspace");
  Check(svi.Create(arena, kStates, kActions) == Status::kOk, "SoftValueIterationWorkspace");
  Check(out.sampling.Create(arena, kSizes) == Status::kOk, "SamplingWorkspace");
  ValueIterationSummary vs;
  Check(SolveValueIteration(mdp, g_reward, {}, vi, g_values, g_policy, &vs) == Status::kOk &&
            vs.termination == Termination::kConverged,
        "SolveValueIteration");
  SoftValueIterationSummary ss;
  Check(SolveSoftValueIteration(mdp, g_reward, {}, svi, g_exact, g_soft_policy, &ss) == Status::kOk,
        "SolveSoftValueIteration");
  Check(PrepareSampling(mdp, g_soft_policy, {}, out.sampling) == Status::kOk, "PrepareSampling");
  g_trajectories.Clear();
  Check(SampleTrajectories(mdp, out.sampling, kTrajectories, kLength, rng, g_trajectories) == Status::kOk,
        "SampleTrajectories");
  for (int s = 0; s < kStates; s += 3) g_hidden[s] = 1;
  Check(OccludeStates(g_hidden, g_trajectories) == Status::kOk, "OccludeStates");
  Check(ValidateTrajectories(mdp, g_trajectories) == Status::kOk, "ValidateTrajectories");
  return out;
}

void RunSolvers() {
  using namespace irl;
  Solved solved = Setup();
  const MdpView mdp = g_mdp.view();
  Arena& arena = *solved.arena;
  ValueIterationWorkspace vi;
  PolicyEvaluationWorkspace pe;
  VisitationWorkspace vis;
  Check(vi.Create(arena, kStates) == Status::kOk, "ValueIterationWorkspace");
  Check(pe.Create(arena, kStates) == Status::kOk, "PolicyEvaluationWorkspace");
  Check(vis.Create(arena, kStates) == Status::kOk, "VisitationWorkspace");
  Check(SolveFiniteHorizonValueIteration(mdp, g_reward, kHorizon, vi, g_exact, g_horizon_policy) == Status::kOk,
        "SolveFiniteHorizonValueIteration");
  Check(EvaluatePolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy), pe, g_exact) == Status::kOk,
        "EvaluatePolicy (deterministic)");
  Check(EvaluatePolicy(mdp, g_reward, std::span<const double>(g_soft_policy), pe, g_exact) == Status::kOk,
        "EvaluatePolicy (stochastic)");
  PolicyEvaluationWorkspace iterative;
  Check(iterative.Create(arena, kStates, PolicyEvaluationMethod::kIterative) == Status::kOk,
        "PolicyEvaluationWorkspace (iterative)");
  Check(EvaluatePolicy(mdp, g_reward, std::span<const double>(g_soft_policy), iterative, g_exact) == Status::kOk &&
            iterative.termination == Termination::kConverged,
        "EvaluatePolicy (iterative)");
  Check(ComputeQValues(mdp, g_reward, g_values, g_q) == Status::kOk, "ComputeQValues");
  Check(ComputeDiscountedVisitation(mdp, g_soft_policy, {}, vis, g_visitation, nullptr) == Status::kOk,
        "ComputeDiscountedVisitation");
  Check(ComputeHorizonVisitation(mdp, g_soft_policy, kHorizon, {}, vis, g_visitation, g_per_step) == Status::kOk,
        "ComputeHorizonVisitation");
  Check(ExpectedFeatureCounts(mdp, g_soft_policy, g_visitation, g_counts) == Status::kOk, "ExpectedFeatureCounts");
}

void RunSamplingAndMetrics() {
  using namespace irl;
  Solved solved = Setup();
  const MdpView mdp = g_mdp.view();
  Rng rng(7);
  Check(ProjectPolicyBySimulation(mdp, solved.sampling, kHorizon, 200, rng, g_occupancy) == Status::kOk,
        "ProjectPolicyBySimulation");
  MetricsWorkspace metrics;
  Check(metrics.Create(*solved.arena, kStates, kActions) == Status::kOk, "MetricsWorkspace");
  LearningMetrics m;
  Check(EvaluateLearnedPolicy(mdp, g_reward, std::span<const std::int32_t>(g_policy), metrics, &m) == Status::kOk &&
            m.ile == 0.0,
        "EvaluateLearnedPolicy (deterministic)");
  Check(EvaluateLearnedPolicy(mdp, g_reward, std::span<const double>(g_soft_policy), metrics, &m) == Status::kOk,
        "EvaluateLearnedPolicy (stochastic)");
  DiscreteSampler<8> sampler;
  const double w[4] = {0.1, 0.2, 0.3, 0.4};
  Check(sampler.Set(w) == Status::kOk, "DiscreteSampler::Set");
  int draws = 0;
  for (int i = 0; i < 1000; ++i) draws += sampler.Sample(rng);
  Check(draws > 0, "DiscreteSampler::Sample");
  TextBuffer<128> text;
  text.Append("v0=").AppendHexBits(g_values[0]).Append(' ').AppendFixed(g_values[0], 6).AppendInt(-3);
  Check(!text.truncated(), "TextBuffer");
}

void RunMaxEnt() {
  using namespace irl;
  Solved solved = Setup();
  const MdpView mdp = g_mdp.view();
  Arena& arena = *solved.arena;
  DemonstrationStatistics stats;
  MaxEntWorkspace maxent;
  Check(stats.Create(arena, kSizes, kLength) == Status::kOk, "DemonstrationStatistics");
  Check(maxent.Create(arena, kSizes, kLength) == Status::kOk, "MaxEntWorkspace");
  Check(ComputeDemonstrationStatistics(mdp, g_trajectories, HiddenSteps::kDropHidden, 1.0, stats) == Status::kOk,
        "ComputeDemonstrationStatistics");
  MaxEntOptions options;
  options.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  options.optimizer.max_iterations = 20;
  Check(SolveMaxEnt(mdp, stats, options, maxent, g_theta, nullptr) == Status::kOk, "SolveMaxEnt (AEG)");
  options.method = MaxEntOptimizer::kLbfgs;
  options.lbfgs.max_iterations = 20;
  Check(SolveMaxEnt(mdp, stats, options, maxent, g_theta, nullptr) == Status::kOk, "SolveMaxEnt (L-BFGS)");
  options.policy = MaxEntPolicy::kStationary;
  Check(ComputeDemonstrationStatistics(mdp, g_trajectories, HiddenSteps::kDropHidden, mdp.discount, stats) ==
            Status::kOk,
        "ComputeDemonstrationStatistics (discounted)");
  Check(SolveMaxEnt(mdp, stats, options, maxent, g_theta, nullptr) == Status::kOk, "SolveMaxEnt (stationary)");
  double value = 0.0;
  Check(EvaluateMaxEntObjective(mdp, stats, options, g_theta, maxent, &value, g_counts) == Status::kOk,
        "EvaluateMaxEntObjective");
}

irl::HiddenDataEmOptions EmOptions() {
  irl::HiddenDataEmOptions options;
  options.max_iterations = 2;
  options.m_step.lbfgs.max_iterations = 10;
  options.m_step.optimizer.max_iterations = 10;
  options.hidden_candidates = g_hidden;
  return options;
}

void RunHiddenDataEm() {
  using namespace irl;
  Solved solved = Setup();
  const MdpView mdp = g_mdp.view();
  HiddenDataEmWorkspace em;
  Check(em.Create(*solved.arena, kSizes, kLength, kTrajectories * kLength, 3) == Status::kOk, "HiddenDataEmWorkspace");
  for (const MaxEntPolicy form : {MaxEntPolicy::kTimeIndexed, MaxEntPolicy::kStationary}) {
    HiddenDataEmOptions options = EmOptions();
    options.m_step.policy = form;
    Check(SolveHiddenDataEm(mdp, g_trajectories, options, em, g_theta, nullptr) == Status::kOk,
          "SolveHiddenDataEm (forward-backward, either policy form)");
  }
  for (const GibbsSampler sampler : {GibbsSampler::kGibbs, GibbsSampler::kBlocked, GibbsSampler::kMultiStepBlocked}) {
    for (const GibbsStart start : {GibbsStart::kForward, GibbsStart::kExactDraw}) {
      HiddenDataEmOptions options = EmOptions();
      options.m_step.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
      options.e_step = EStepMethod::kGibbs;
      options.gibbs.sampler = sampler;
      options.restarts = 2;
      options.gibbs.max_samples = 30;
      options.gibbs.max_chains = 2;
      options.gibbs.start = start;
      Check(SolveHiddenDataEm(mdp, g_trajectories, options, em, g_theta, nullptr) == Status::kOk,
            "SolveHiddenDataEm (each E-step)");
    }
  }
}

// Enumeration is exponential in the hidden steps: a 6-state MDP with short demonstrations.
void RunEnumeration() {
  using namespace irl;
  static FixedMdp<6, 2, 3, 4> small;
  static FixedTrajectories<6, 36> demos;
  static FixedArena<irl::HiddenDataEmWorkspace::Bytes({6, 2, 3, 4}, 6, 36, 1) +
                    irl::SoftValueIterationWorkspace::Bytes(6, 2) + irl::SamplingWorkspace::Bytes({6, 2, 3, 4}) +
                    16 * alignof(std::max_align_t)>
      arena_storage;
  static double weights[4];
  static double reward[12];
  static double values[6];
  static double policy[12];
  static std::uint8_t hidden[6] = {0, 1, 0, 0, 1, 0};
  Rng rng(11);
  RandomMdpOptions options;
  options.states = 6;
  options.actions = 2;
  options.min_successors = 2;
  options.max_successors = 3;
  options.features = 4;
  Check(GenerateRandomMdp(options, rng, small, weights) == Status::kOk, "GenerateRandomMdp (small)");
  const MdpView mdp = small.view();
  Check(ComputeReward(mdp, weights, reward) == Status::kOk, "ComputeReward (small)");
  Arena& arena = arena_storage.arena();
  arena.Reset();
  SoftValueIterationWorkspace svi;
  SamplingWorkspace sampling;
  HiddenDataEmWorkspace em;
  Check(svi.Create(arena, 6, 2) == Status::kOk, "SoftValueIterationWorkspace (small)");
  Check(sampling.Create(arena, {6, 2, 3, 4}) == Status::kOk, "SamplingWorkspace (small)");
  Check(em.Create(arena, {6, 2, 3, 4}, 6, 36, 1) == Status::kOk, "HiddenDataEmWorkspace (small)");
  SoftValueIterationSummary ss;
  Check(SolveSoftValueIteration(mdp, reward, {}, svi, values, policy, &ss) == Status::kOk,
        "SolveSoftValueIteration (small)");
  Check(PrepareSampling(mdp, policy, {}, sampling) == Status::kOk, "PrepareSampling (small)");
  Check(SampleTrajectories(mdp, sampling, 6, 6, rng, demos) == Status::kOk, "SampleTrajectories (small)");
  Check(OccludeStates(hidden, demos) == Status::kOk, "OccludeStates (small)");
  HiddenDataEmOptions em_options;
  em_options.e_step = EStepMethod::kEnumeration;
  em_options.max_iterations = 2;
  em_options.hidden_candidates = hidden;
  double theta[4] = {};
  Check(SolveHiddenDataEm(mdp, demos, em_options, em, theta, nullptr) == Status::kOk,
        "SolveHiddenDataEm (enumeration)");
}

void RunStochasticMSteps() {
  using namespace irl;
  Solved solved = Setup();
  const MdpView mdp = g_mdp.view();
  HiddenDataEmWorkspace em;
  Check(em.Create(*solved.arena, kSizes, kLength, kTrajectories * kLength, 1) == Status::kOk, "HiddenDataEmWorkspace");
  for (const StochasticMStep variant : {StochasticMStep::kSgd, StochasticMStep::kSgdApprox, StochasticMStep::kSgdEmpirical}) {
    for (const SgdPolicy policy : {SgdPolicy::kTimeIndexed, SgdPolicy::kStationary}) {
      for (const SgdVisitation visitation : {SgdVisitation::kRecursive, SgdVisitation::kCarried}) {
        HiddenDataEmOptions options = EmOptions();
        options.m_step_method = MStepMethod::kStochastic;
        options.stochastic.variant = variant;
        options.stochastic.iterations = 50;
        options.stochastic.policy = policy;
        options.stochastic.visitation = visitation;
        Check(SolveHiddenDataEm(mdp, g_trajectories, options, em, g_theta, nullptr) == Status::kOk,
              "SolveHiddenDataEm (stochastic M-step)");
      }
    }
  }
}

void RunIrlStar() {
  using namespace irl;
  Solved solved = Setup();
  IrlStarWorkspace star;
  Check(star.Create(*solved.arena, kSizes, kLength) == Status::kOk, "IrlStarWorkspace");
  IrlStarOptions options;
  options.optimizer.max_evaluations = 40;
  Check(SolveIrlStar(g_mdp.view(), g_trajectories, options, star, g_theta, nullptr) == Status::kOk, "SolveIrlStar");
}

// Transition learning (irl/dynamics).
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
  Setup();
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
  Check(CountFeatureConstraints(g_transition_features, g_trajectories, g_feature_constraints, &counts) == Status::kOk,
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
  Check(SolveFeatureProbabilitiesExact(constraints, kTransitionFeatures, {}, exact, g_feature_probabilities, nullptr) ==
            Status::kOk,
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

// The worlds of the experiments (irl/domains).
void RunDomains() {
  using namespace irl;
  static FixedMdp<kPatrolStates, kPatrolActions, kPatrolSuccessors, kPatrolFeatures> patrol;
  static double patrol_weights[kPatrolFeatures];
  static double patrol_positions[2 * kPatrolStates];
  static std::int32_t intended[kPatrolStates * kPatrolActions];
  static std::uint8_t masks[kPatrolStates * kPatrolActions];
  const PatrolOptions patrol_options;
  Check(BuildPatrolMdp(patrol_options, patrol) == Status::kOk, "BuildPatrolMdp");
  Check(PatrolTrueWeights(patrol_options, patrol_weights) == Status::kOk, "PatrolTrueWeights");
  Check(PatrolStatePositions(patrol_options, patrol_positions) == Status::kOk, "PatrolStatePositions");
  Check(PatrolTransitionFeatureTable(intended, masks) == Status::kOk, "PatrolTransitionFeatureTable");

  static FixedMdp<kFugitiveDefaultStates, kFugitiveActions, kFugitiveSuccessors, kFugitiveFeatures> fugitive;
  static double fugitive_weights[kFugitiveFeatures];
  static std::uint8_t fugitive_hidden[kFugitiveDefaultStates];
  static FixedTrajectories<8, 80> fugitive_demos;
  const FugitiveOptions fugitive_options;
  Rng rng(5);
  Check(BuildFugitiveMdp(fugitive_options, fugitive) == Status::kOk, "BuildFugitiveMdp");
  Check(FugitiveTrueWeights(fugitive_options, fugitive_weights) == Status::kOk, "FugitiveTrueWeights");
  Check(FugitiveLastColumnOcclusion(fugitive_options, fugitive_hidden) == Status::kOk, "FugitiveLastColumnOcclusion");
  Check(SampleFugitiveUavOcclusion(fugitive_options, {}, rng, fugitive_hidden) == Status::kOk,
        "SampleFugitiveUavOcclusion");
  fugitive_demos.Clear();
  for (int i = 0; i < 4; ++i) {
    Check(fugitive_demos.Begin() == Status::kOk, "TrajectoryStorage::Begin");
    for (std::int32_t t = 0; t < 5; ++t) {
      Check(fugitive_demos.Append(Step{t, 0}) == Status::kOk, "TrajectoryStorage::Append");
    }
  }
  Check(OccludeFugitiveByUav(fugitive_options, {}, rng, fugitive_hidden, fugitive_demos) == Status::kOk,
        "OccludeFugitiveByUav");

  static FixedMdp<kBallSortingExpertStates, kBallSortingExpertActions, kBallSortingExpertSuccessors,
                  kBallSortingExpertFeatures>
      expert;
  static FixedMdp<kBallSortingRobotStates, kBallSortingRobotActions, kBallSortingRobotSuccessors,
                  kBallSortingRobotFeatures>
      robot;
  static BallSortingTimeTable times;
  static FixedTrajectories<4 * kBallsPerType, 4 * kBallsPerType * 8> observed;
  static FixedTrajectories<4 * kBallsPerType, 4 * kBallsPerType * 8> complete;
  static double robot_weights[kBallSortingRobotFeatures];
  static std::int32_t robot_policy[kBallSortingRobotStates];
  Check(ComputeBallSortingTimeTable({}, times) == Status::kOk, "ComputeBallSortingTimeTable");
  Check(BuildBallSortingExpertMdp({}, times, expert) == Status::kOk, "BuildBallSortingExpertMdp");
  Check(GenerateHumanDemonstrations({}, {}, rng, observed, &complete) == Status::kOk, "GenerateHumanDemonstrations");
  Check(EstimateBallSortingTimeTable(complete, 1.0, times) == Status::kOk, "EstimateBallSortingTimeTable");
  Check(BallSortingRobotWeights(kBallSortingTrueWeights, robot_weights) == Status::kOk, "BallSortingRobotWeights");
  Check(BuildBallSortingRobotMdp({}, robot) == Status::kOk, "BuildBallSortingRobotMdp");
  static double robot_reward[kBallSortingRobotStates * kBallSortingRobotActions];
  static double robot_values[kBallSortingRobotStates];
  static FixedArena<ValueIterationWorkspace::Bytes(kBallSortingRobotStates) + 4 * alignof(std::max_align_t)> vi_arena;
  vi_arena.arena().Reset();
  ValueIterationWorkspace vi;
  Check(vi.Create(vi_arena.arena(), kBallSortingRobotStates) == Status::kOk, "ValueIterationWorkspace (robot)");
  Check(ComputeReward(robot.view(), robot_weights, robot_reward) == Status::kOk, "ComputeReward (robot)");
  Check(SolveValueIteration(robot.view(), robot_reward, {}, vi, robot_values, robot_policy, nullptr) == Status::kOk,
        "SolveValueIteration (robot)");
  BallSortingScore score;
  Check(ScoreRobotSortingPolicy(robot.view(), robot_policy, kBallsPerType, &score) == Status::kOk,
        "ScoreRobotSortingPolicy");
  Check(SimulateRobotSorting(robot.view(), robot_policy, kBallsPerType, rng, &score) == Status::kOk,
        "SimulateRobotSorting");

  // The patrol task: the patrollers' run, the observer's forecasts, plans and one attempt.
  {
    constexpr std::int32_t kTaskHorizon = 60;
    constexpr std::int32_t kSteps = 301;
    static const PatrolViewTable views(kPatrolSmallTask);
    static FixedArena<2 * SamplingWorkspace::Bytes(PatrolOptions::sizes()) + ValueIterationWorkspace::Bytes(kPatrolStates) +
                      PatrolObserverWorkspace::Bytes(PatrolOptions::sizes(), 2, kPatrolSmallTask, kTaskHorizon)>
        memory;
    static double reward[kPatrolStates * kPatrolActions];
    static double values[kPatrolStates];
    static std::int32_t optimal[kPatrolStates];
    static double policy[kPatrolStates * kPatrolActions];
    static SamplingWorkspace samplers[2];
    static MdpView mdps[2];
    static std::int32_t states[2 * kSteps];
    static std::int32_t actions[2 * kSteps];
    static FixedTrajectories<2, 2 * kSteps> seen;
    static PatrolObserverWorkspace observer;
    static PatrolAttemptOutcome outcome;
    static const PatrolInteraction game;
    static const std::int32_t profile[2] = {PatrolInteraction::kSidestep, PatrolInteraction::kStop};
    const InteractionModel model = game.model(2);
    ValueIterationWorkspace patrol_vi;
    Check(patrol_vi.Create(memory.arena(), kPatrolStates) == Status::kOk, "ValueIterationWorkspace::Create");
    Check(ComputeReward(patrol.view(), patrol_weights, reward) == Status::kOk &&
              SolveValueIteration(patrol.view(), reward, {}, patrol_vi, values, optimal, nullptr) == Status::kOk &&
              DeterministicToStochastic(patrol.view(), optimal, policy) == Status::kOk,
          "the patrollers' policy");
    for (int i = 0; i < 2; ++i) {
      mdps[i] = patrol.view();
      Check(samplers[i].Create(memory.arena(), patrol.view().sizes) == Status::kOk &&
                PrepareSampling(patrol.view(), policy, {}, samplers[i]) == Status::kOk,
            "PrepareSampling");
    }
    const JointAgents agents{mdps, samplers, profile};
    const PatrolMissionView mission{2, kSteps, states, actions};
    Rng patrol_rng(3);
    Check(SimulatePatrolMission(model, agents, 20, patrol_rng, mission) == Status::kOk, "SimulatePatrolMission");
    Check(observer.Create(memory.arena(), patrol.view().sizes, 2, kPatrolSmallTask, kTaskHorizon) == Status::kOk,
          "PatrolObserverWorkspace::Create");
    PatrolAttemptOptions options;
    options.observe_steps = 60;
    options.limit_steps = 300;
    options.rollouts = 8;
    const auto learn = [&](const TrajectoryStorage&, std::span<const std::uint8_t>, double, PatrolLearned& learned) {
      for (std::size_t f = 0; f < learned.weights.size(); ++f) learned.weights[f] = patrol_weights[f % kPatrolFeatures];
      learned.profile[0] = profile[0];
      learned.profile[1] = profile[1];
      learned.interactions = true;
      return Status::kOk;
    };
    Check(RunPatrolAttempt(kPatrolSmallTask, views, model, mdps, mission, 0.5, options, learn, [] { return 0.0; },
                           patrol_rng, observer, seen, outcome) == Status::kOk &&
              outcome.plans >= 1,
          "RunPatrolAttempt");
    options.random_start = true;
    Check(RunPatrolAttempt(kPatrolSmallTask, views, model, mdps, mission, 0.5, options, learn, [] { return 0.0; },
                           patrol_rng, observer, seen, outcome) == Status::kOk,
          "RunPatrolAttempt (random start)");
  }
}

// Several interacting experts (irl/multi): the game's equilibria, joint sampling and projection,
// and mIRL*, mIRL*+ne and mIRL*+Int on the corridor of tests/multi.
constexpr int kJointTrajectories = 4;
constexpr int kJointLength = 24;
constexpr std::size_t kJointSteps = 2 * kJointTrajectories * kJointLength;
constexpr irl::MdpSizes kCorridorSizes{irl::testing::kCorridorStates, 3, 2, irl::testing::kCorridorFeatures};
constexpr irl::MdpSizes kCorridorPair[2] = {kCorridorSizes, kCorridorSizes};
constexpr irl::MirlStarCapacity kMirlCapacity{2, 5, 2 * kJointTrajectories, kJointSteps, kJointLength, 8};
irl::FixedArena<irl::MirlStarWorkspace::Bytes(kCorridorPair, kMirlCapacity) +
                2 * irl::SamplingWorkspace::Bytes(kCorridorSizes) + 2 * irl::ValueIterationWorkspace::Bytes(16) +
                32 * alignof(std::max_align_t)>
    g_multi_arena;
irl::testing::CorridorMdp g_corridor[2];
irl::FixedTrajectories<2 * kJointTrajectories, kJointSteps> g_joint;
irl::MirlStarWorkspace g_mirl;
constexpr irl::MultiHiddenDataEmCapacity kMhdemCapacity{2, kJointLength, 48 * 48, 5, kJointTrajectories,
                                                        irl::JointChainCodes(2, irl::testing::kCorridorStates, 2), 2};
irl::FixedArena<irl::MultiHiddenDataEmWorkspace::Bytes(kCorridorPair, kMhdemCapacity) + 16 * alignof(std::max_align_t)>
    g_mhdem_arena;
irl::MultiHiddenDataEmWorkspace g_mhdem;
irl::Step g_joint_scratch[2 * kJointLength];

void RunMultiAgent() {
  using namespace irl;
  using namespace irl::testing;
  Arena& arena = g_multi_arena.arena();
  arena.Reset();
  static std::int32_t profiles[10];
  std::int32_t count = 0;
  static const testing::CorridorInteraction data;
  const InteractionModel model = data.model();
  Check(FindPureEquilibria(model.game, 2, profiles, &count) == Status::kOk && count == 5, "FindPureEquilibria");
  static MdpView mdps[2];
  static SamplingWorkspace samplers[2];
  static double reward[kCorridorStates * 3], values[kCorridorStates], stochastic[kCorridorStates * 3];
  static std::int32_t policy[kCorridorStates];
  const auto weights = CorridorWeights();
  for (int i = 0; i < 2; ++i) {
    Check(BuildCorridor(i, g_corridor[i]), "BuildCorridor");
    mdps[i] = g_corridor[i].view();
    ValueIterationWorkspace vi;
    Check(vi.Create(arena, kCorridorStates) == Status::kOk, "ValueIterationWorkspace (corridor)");
    Check(ComputeReward(mdps[i], weights, reward) == Status::kOk, "ComputeReward (corridor)");
    Check(SolveValueIteration(mdps[i], reward, {}, vi, values, policy, nullptr) == Status::kOk,
          "SolveValueIteration (corridor)");
    Check(DeterministicToStochastic(mdps[i], policy, stochastic) == Status::kOk, "DeterministicToStochastic");
    Check(samplers[i].Create(arena, kCorridorSizes) == Status::kOk, "SamplingWorkspace (corridor)");
    Check(PrepareSampling(mdps[i], stochastic, {}, samplers[i]) == Status::kOk, "PrepareSampling (corridor)");
  }
  const JointAgents agents{mdps, samplers, std::span<const std::int32_t>(profiles + 6, 2)};
  Rng rng(5);
  g_joint.Clear();
  Check(SampleJointTrajectories(model, agents, kJointTrajectories, kJointLength, rng, g_joint_scratch, g_joint) ==
            Status::kOk,
        "SampleJointTrajectories");
  static std::uint8_t flags[kJointSteps];
  static double rho[kCorridorStates], sigma[kCorridorStates * 3], mu[kCorridorStates], mu_scratch[kCorridorStates];
  Check(ObservedInteractionShares(model, g_joint, 0, 3, 0.95, std::span<std::uint8_t>(flags, static_cast<std::size_t>(g_joint.total_steps())), rho, sigma) ==
            Status::kOk,
        "ObservedInteractionShares");
  Check(InteractionVisitation(mdps[0], stochastic, rho, sigma, model.completion, mdps[0].initial, 1e-9, 2000, mu,
                              mu_scratch) == Status::kOk,
        "InteractionVisitation");
  Check(g_mirl.Create(arena, kCorridorPair, kMirlCapacity) == Status::kOk, "MirlStarWorkspace");
  static double theta[2 * kCorridorFeatures];
  for (const InteractionHandling handling :
       {InteractionHandling::kIgnore, InteractionHandling::kKnownEquilibrium, InteractionHandling::kWeighted}) {
    MirlStarOptions options;
    options.interaction = handling;
    options.equilibria = handling == InteractionHandling::kKnownEquilibrium ? std::span<const std::int32_t>(profiles + 6, 2)
                                                                          : std::span<const std::int32_t>(profiles, 10);
    options.optimizer.max_evaluations = 30;
    options.rollouts = 2;
    for (double& x : theta) x = 0.0;
    Check(SolveMirlStar(model, mdps, g_joint, options, g_mirl, theta, nullptr) == Status::kOk, "SolveMirlStar");
  }
  // Multi-agent Hidden Data EM with every sampler and both exact E-steps, the end cells hidden.
  static const std::uint8_t hidden[kCorridorStates] = {1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1};
  static std::uint8_t candidates[2 * kCorridorStates];
  for (int i = 0; i < 2 * kCorridorStates; ++i) candidates[i] = hidden[i % kCorridorStates];
  Check(OccludeStates(hidden, g_joint) == Status::kOk, "OccludeStates (joint)");
  g_mhdem_arena.arena().Reset();
  Check(g_mhdem.Create(g_mhdem_arena.arena(), kCorridorPair, kMhdemCapacity) == Status::kOk, "MultiHiddenDataEmWorkspace");
  for (int sampler = 0; sampler < 8; ++sampler) {
    MultiHiddenDataEmOptions options;
    options.equilibrium = std::span<const std::int32_t>(profiles + 6, 2);
    options.hidden_candidates = candidates;
    options.e_step = sampler == 4 ? JointEStep::kEnumeration
                                  : (sampler == 5 ? JointEStep::kForwardBackward : JointEStep::kGibbs);
    options.gibbs.sampler = sampler == 6 ? JointSampler::kAgentPaths : static_cast<JointSampler>(sampler % 4);
    options.gibbs.agent_proposals = sampler == 7 ? 1 : 0;  // blocked Gibbs with whole-part proposals
    options.gibbs.samples = 3;
    options.gibbs.burn_in = 1;
    options.max_iterations = 2;
    options.max_completions = 100'000'000;
    for (double& x : theta) x = 0.0;
    const Status s = SolveMultiHiddenDataEm(model, mdps, g_joint, options, g_mhdem, theta, nullptr);
    Check(s == Status::kOk || (sampler == 4 && s == Status::kCapacityExceeded), "SolveMultiHiddenDataEm");
  }
}

// The trap itself: every replaced form called once, each through a volatile pointer so that the
// compiler cannot drop the pair. main checks that every name in kSelfTestNames was noted, so a
// form that is not replaced, or replaced but not counted, fails this group.
constexpr const char* kSelfTestNames[] = {
    "operator new", "operator new[]", "operator new (nothrow)", "operator new[] (nothrow)",
    "operator new (aligned)", "operator new[] (aligned)", "operator new (aligned, nothrow)",
    "operator new[] (aligned, nothrow)", "operator delete", "operator delete[]", "operator delete (sized)",
    "operator delete[] (sized)", "operator delete (nothrow)", "operator delete[] (nothrow)",
    "operator delete (aligned)", "operator delete[] (aligned)", "operator delete (sized, aligned)",
    "operator delete[] (sized, aligned)", "operator delete (aligned, nothrow)",
    "operator delete[] (aligned, nothrow)",
};
#if !defined(__SANITIZE_ADDRESS__)
// The C forms, called first and checked among the calls noted before any operator ran (operator
// new and delete call malloc, free and posix_memalign themselves).
constexpr const char* kSelfTestCNames[] = {"malloc",         "calloc",   "realloc", "free",    "aligned_alloc",
                                           "posix_memalign", "memalign", "valloc",  "pvalloc"};
#endif
int g_c_calls = 0;  // calls noted when the C block ended
void* volatile g_sink = nullptr;

void RunTrapSelfTest() {
#if !defined(__SANITIZE_ADDRESS__)
  g_sink = std::malloc(8);
  std::free(g_sink);
  g_sink = std::calloc(2, 8);
  std::free(g_sink);
  g_sink = std::malloc(8);
  g_sink = std::realloc(g_sink, 32);
  std::free(g_sink);
  g_sink = std::aligned_alloc(64, 64);
  std::free(g_sink);
  void* p = nullptr;
  if (posix_memalign(&p, 64, 64) == 0) g_sink = p;
  std::free(g_sink);
  g_sink = memalign(64, 64);
  std::free(g_sink);
  g_sink = valloc(64);
  std::free(g_sink);
  g_sink = pvalloc(64);
  std::free(g_sink);
#endif
  g_c_calls = g_allocations;
  const std::align_val_t wide{64};
  g_sink = ::operator new(8);
  ::operator delete(g_sink);
  g_sink = ::operator new[](8);
  ::operator delete[](g_sink);
  g_sink = ::operator new(8, std::nothrow);
  ::operator delete(g_sink, std::nothrow);
  g_sink = ::operator new[](8, std::nothrow);
  ::operator delete[](g_sink, std::nothrow);
  g_sink = ::operator new(8, wide);
  ::operator delete(g_sink, wide);
  g_sink = ::operator new[](8, wide);
  ::operator delete[](g_sink, wide);
  g_sink = ::operator new(8, wide, std::nothrow);
  ::operator delete(g_sink, wide, std::nothrow);
  g_sink = ::operator new[](8, wide, std::nothrow);
  ::operator delete[](g_sink, wide, std::nothrow);
  g_sink = ::operator new(8);
  ::operator delete(g_sink, std::size_t{8});
  g_sink = ::operator new[](8);
  ::operator delete[](g_sink, std::size_t{8});
  g_sink = ::operator new(8, wide);
  ::operator delete(g_sink, std::size_t{8}, wide);
  g_sink = ::operator new[](8, wide);
  ::operator delete[](g_sink, std::size_t{8}, wide);
  g_sink = ::operator new(8);
  ::operator delete(g_sink, std::nothrow);  // the remaining nothrow and aligned deletes
  g_sink = ::operator new[](8);
  ::operator delete[](g_sink, std::nothrow);

}

struct Group {
  const char* name;
  void (*run)();
};
constexpr Group kGroups[] = {
    {"solvers", RunSolvers},
    {"sampling-and-metrics", RunSamplingAndMetrics},
    {"maxent", RunMaxEnt},
    {"hidden-data-em", RunHiddenDataEm},
    {"enumeration", RunEnumeration},
    {"stochastic-m-steps", RunStochasticMSteps},
    {"irl-star", RunIrlStar},
    {"transition-learning", RunTransitionLearning},
    {"domains", RunDomains},
    {"multi-agent", RunMultiAgent},
    {"trap-self-test", RunTrapSelfTest},
};

/// Whether `name` is among the first `limit` calls noted.
bool Noted(const char* name, int limit) {
  for (int k = 0; k < g_allocations && k < kMaxNoted && k < limit; ++k) {
    if (std::strcmp(g_noted[k], name) == 0) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  g_trapping = true;  // before any entry point has run in this process
  const Group* group = nullptr;
  for (const Group& g : kGroups) {
    if (argc == 2 && std::strcmp(argv[1], g.name) == 0) group = &g;
  }
  if (group != nullptr) group->run();
  g_trapping = false;
  if (group == nullptr) {
    std::fprintf(stderr, "usage: core_no_allocation_test <group>; groups:");
    for (const Group& g : kGroups) std::fprintf(stderr, " %s", g.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  const int allocations = g_allocations;
  if (group->run == RunTrapSelfTest) {
    int missing = 0;
    for (const char* name : kSelfTestNames) {
      if (!Noted(name, kMaxNoted)) {
        std::fprintf(stderr, "the trap did not see %s\n", name);
        ++missing;
      }
    }
#if !defined(__SANITIZE_ADDRESS__)
    for (const char* name : kSelfTestCNames) {
      if (!Noted(name, g_c_calls)) {
        std::fprintf(stderr, "the trap did not see a direct call of %s\n", name);
        ++missing;
      }
    }
#endif
    std::printf("trap-self-test: %d calls noted, %d of the replaced forms missing\n", allocations, missing);
    return missing == 0 && allocations > 0 ? 0 : 1;
  }
  for (int k = 0; k < allocations && k < kMaxNoted; ++k) {
    std::fprintf(stderr, "%s called inside the trapped region\n", g_noted[k]);
  }
  for (int k = 0; k < g_failures && k < kMaxNoted; ++k) std::fprintf(stderr, "FAILED: %s\n", g_failed[k]);
  std::printf("%s: %d allocations inside the trapped region; %d checks passed, %d failed\n", group->name, allocations,
              g_checks - g_failures, g_failures);
  return allocations == 0 && g_failures == 0 ? 0 : 1;
}
