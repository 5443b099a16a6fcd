#include "trials.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <span>

#include "irl/host/learners.hpp"
#include "irl/platform/clock.hpp"

namespace irl::experiments {

namespace {

/// Sets *out to the value among `values` whose name_of() is `name`; false if none is. Names are
/// the learner registry's (irl/host/learners.hpp) where it has them, hyphenated like the `irl`
/// program's elsewhere; a '_' in `name` is read as '-', as older result files spell them.
template <class E, std::size_t N, class NameOf>
bool ParseByName(std::string name, const E (&values)[N], NameOf name_of, E* out) {
  for (char& c : name) c = c == '_' ? '-' : c;
  for (const E v : values) {
    if (name == name_of(v)) {
      *out = v;
      return true;
    }
  }
  return false;
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// Heap memory for an Arena, allocated once per trial.
class Memory {
 public:
  explicit Memory(std::size_t bytes) : bytes_(bytes + 64 * alignof(std::max_align_t)), arena_(bytes_.data(), bytes_.size()) {}
  Memory(const Memory&) = delete;
  Memory& operator=(const Memory&) = delete;
  Arena& arena() { return arena_; }

 private:
  std::vector<std::byte> bytes_;
  Arena arena_;
};

/// Up to 512 trajectories and 8192 steps; R1's largest point (100 x 10) fits.
using Demonstrations = FixedTrajectories<512, 8192>;

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  [[nodiscard]] double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// CPU time used by the calling thread.
class ThreadCpuStopwatch {
 public:
  ThreadCpuStopwatch() : start_(Now()) {}
  [[nodiscard]] double Seconds() const { return Now() - start_; }

 private:
  static double Now() {
    timespec ts{};
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return kNan;
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double start_;
};

/// The optimal deterministic policy of the reward `weights` . phi on `mdp` (value iteration).
Status OptimalPolicy(const MdpView& mdp, std::span<const double> weights, std::vector<std::int32_t>* policy) {
  std::vector<double> reward(mdp.sizes.rows());
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, reward));
  std::vector<double> scratch(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> values(scratch.size());
  policy->assign(scratch.size(), 0);
  ValueIterationWorkspace workspace;
  workspace.next_values = scratch;
  return SolveValueIteration(mdp, reward, {}, workspace, values, *policy, nullptr);
}

/// ILE and LBA of the optimal policy of `weights` under `true_reward`.
Status Score(const MdpView& mdp, std::span<const double> true_reward, std::span<const double> weights,
             LearningMetrics* metrics) {
  std::vector<std::int32_t> policy;
  IRL_RETURN_IF_ERROR(OptimalPolicy(mdp, weights, &policy));
  Memory memory(MetricsWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
  MetricsWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), mdp.num_states(), mdp.num_actions()));
  return EvaluateLearnedPolicy(mdp, true_reward, std::span<const std::int32_t>(policy), workspace, metrics);
}

/// `count` trajectories of `length` steps of the stochastic `policy` (S x A rows) from the MDP's
/// start.
Status SamplePolicy(const MdpView& mdp, std::span<const double> policy, int count, int length, Rng& rng,
                    TrajectoryStorage& set) {
  if (static_cast<std::size_t>(count) > set.trajectory_capacity() ||
      static_cast<std::size_t>(count) * static_cast<std::size_t>(length) > set.step_capacity()) {
    return Status::kCapacityExceeded;
  }
  Memory memory(SamplingWorkspace::Bytes(mdp.sizes));
  SamplingWorkspace sampling;
  IRL_RETURN_IF_ERROR(sampling.Create(memory.arena(), mdp.sizes));
  IRL_RETURN_IF_ERROR(PrepareSampling(mdp, policy, {}, sampling));
  return SampleTrajectories(mdp, sampling, count, length, rng, set);
}

/// `count` trajectories of `length` steps of the deterministic `policy` from the MDP's start.
Status SampleExpert(const MdpView& mdp, const std::vector<std::int32_t>& policy, int count, int length, Rng& rng,
                    TrajectoryStorage& set) {
  std::vector<double> stochastic(mdp.sizes.rows());
  IRL_RETURN_IF_ERROR(DeterministicToStochastic(mdp, policy, stochastic));
  return SamplePolicy(mdp, stochastic, count, length, rng, set);
}

/// The random MDP of R1 and R2 (6 states, 4 actions, 4 features; RandomMdpOptions' defaults),
/// drawn from stream 1 of the trial seed, with its true reward and optimal policy.
struct RandomMdpProblem {
  RandomMdpOptions options;
  std::unique_ptr<FixedMdp<6, 4, 3, 4>> storage = std::make_unique<FixedMdp<6, 4, 3, 4>>();
  std::vector<double> true_weights;
  std::vector<double> true_reward;
  std::vector<std::int32_t> optimal;

  [[nodiscard]] MdpView mdp() const { return storage->view(); }
};

/// Draws `p`'s MDP and true weights for the trial seed `seed` and solves them.
Status MakeRandomMdpProblem(std::uint64_t seed, RandomMdpProblem* p) {
  p->true_weights.assign(static_cast<std::size_t>(p->options.features), 0.0);
  Rng problem_rng(SeedStream(seed, 1));
  IRL_RETURN_IF_ERROR(GenerateRandomMdp(p->options, problem_rng, *p->storage, p->true_weights));
  p->true_reward.assign(p->mdp().sizes.rows(), 0.0);
  IRL_RETURN_IF_ERROR(ComputeReward(p->mdp(), p->true_weights, p->true_reward));
  return OptimalPolicy(p->mdp(), p->true_weights, &p->optimal);
}

/// R2's occlusion: a random permutation of the `states` states from stream 3 of the trial seed,
/// whose first `count` are hidden (so the hidden sets are nested as the count grows). Sets
/// `hidden` and `observed` (S each) to the mask and its complement.
void R2Occlusion(std::uint64_t seed, int states, int count, std::vector<std::uint8_t>* hidden,
                 std::vector<std::uint8_t>* observed) {
  std::vector<std::int32_t> order(static_cast<std::size_t>(states));
  for (std::size_t s = 0; s < order.size(); ++s) order[s] = static_cast<std::int32_t>(s);
  Rng occlusion_rng(SeedStream(seed, 3));
  for (std::size_t i = order.size() - 1; i > 0; --i) {
    const std::size_t j = occlusion_rng.UniformBelow(static_cast<std::uint32_t>(i + 1));
    std::swap(order[i], order[j]);
  }
  hidden->assign(order.size(), 0);
  observed->assign(order.size(), 1);
  for (int k = 0; k < count; ++k) {
    (*hidden)[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = 1;
    (*observed)[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = 0;
  }
}

void CountSteps(const TrajectoryStorage& set, int* total, int* hidden) {
  *total = set.total_steps();
  *hidden = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (const Step& x : set.Trajectory(i)) *hidden += x.state_observed() ? 0 : 1;
  }
}

/// MaxEnt IRL from zero weights on the statistics of `set` under `hidden`, with MaxEntOptions'
/// defaults but for the L2 weight `l2`. If `dual` is not null it receives the unregularised
/// dual at the learned weights.
Status LearnMaxEnt(const MdpView& mdp, const TrajectoryStorage& set, HiddenSteps hidden, int max_length,
                   std::vector<double>* weights, int* evaluations, double l2 = MaxEntOptions{}.l2,
                   double* dual = nullptr) {
  Memory memory(DemonstrationStatistics::Bytes(mdp.sizes, max_length) + MaxEntWorkspace::Bytes(mdp.sizes, max_length));
  DemonstrationStatistics stats;
  MaxEntWorkspace workspace;
  IRL_RETURN_IF_ERROR(stats.Create(memory.arena(), mdp.sizes, max_length));
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), mdp.sizes, max_length));
  MaxEntOptions options;
  options.l2 = l2;
  IRL_RETURN_IF_ERROR(ComputeDemonstrationStatistics(mdp, set, hidden, options.discount, stats));
  weights->assign(static_cast<std::size_t>(mdp.num_features()), 0.0);
  OptimizerSummary summary;
  IRL_RETURN_IF_ERROR(SolveMaxEnt(mdp, stats, options, workspace, *weights, &summary));
  *evaluations = summary.evaluations;
  if (dual != nullptr) {
    IRL_RETURN_IF_ERROR(EvaluateMaxEntDual(mdp, stats, options.discount, *weights, workspace, dual, {}));
  }
  return Status::kOk;
}

/// IRL* from `start` (random weights drawn with `seed`); `observed` is Obs(S) (empty: the states
/// seen in the data).
Status LearnIrlStar(const MdpView& mdp, const TrajectoryStorage& set, std::span<const std::uint8_t> observed,
                    int max_length, int max_evaluations, IrlStarStart start, std::uint64_t seed,
                    std::vector<double>* weights, int* evaluations) {
  Memory memory(IrlStarWorkspace::Bytes(mdp.sizes, max_length));
  IrlStarWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), mdp.sizes, max_length));
  IrlStarOptions options;
  options.observed_states = observed;
  if (max_evaluations > 0) options.optimizer.max_evaluations = max_evaluations;
  weights->assign(static_cast<std::size_t>(mdp.num_features()), 0.0);
  Rng rng(seed);
  if (start == IrlStarStart::kRandom) {
    for (double& w : *weights) w = 2.0 * rng.NextDouble() - 1.0;
  }
  OptimizerSummary summary;
  IRL_RETURN_IF_ERROR(SolveIrlStar(mdp, set, options, workspace, *weights, &summary));
  *evaluations = summary.evaluations;
  return Status::kOk;
}

/// Hidden Data EM with the forward-backward E-step; `candidates` as HiddenDataEmOptions.
Status LearnHiddenDataEm(const MdpView& mdp, const TrajectoryStorage& set, std::span<const std::uint8_t> candidates,
                         int max_length, std::uint64_t seed, std::vector<double>* weights, int* iterations,
                         double l2 = MaxEntOptions{}.l2, bool shortcut = true) {
  Memory memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, max_length));
  HiddenDataEmWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), mdp.sizes, max_length));
  HiddenDataEmOptions options;
  options.e_step = EStepMethod::kForwardBackward;
  options.hidden_candidates = candidates;
  options.seed = seed;
  // The M-step solves the same program as LearnMaxEnt, with the same optimiser settings, so that
  // without occlusion (where Hidden Data EM reduces to MaxEnt IRL) the two coincide (R3).
  options.m_step = MaxEntOptions{};
  options.m_step.l2 = l2;
  options.complete_data_shortcut = shortcut;
  weights->assign(static_cast<std::size_t>(mdp.num_features()), 0.0);
  HiddenDataEmSummary summary;
  IRL_RETURN_IF_ERROR(SolveHiddenDataEm(mdp, set, options, workspace, *weights, &summary));
  *iterations = summary.iterations;
  return Status::kOk;
}

/// The fugitive grid, its true reward and the fugitive's optimal policy.
struct FugitiveProblem {
  FugitiveOptions options;
  FugitiveMdp storage;
  std::vector<double> weights;
  std::vector<double> reward;
  std::vector<std::int32_t> policy;

  [[nodiscard]] MdpView mdp() const { return storage.view(); }
};

Status MakeFugitiveProblem(FugitiveProblem* p) {
  IRL_RETURN_IF_ERROR(BuildFugitiveMdp(p->options, p->storage));
  p->weights.assign(kFugitiveFeatures, 0.0);
  IRL_RETURN_IF_ERROR(FugitiveTrueWeights(p->options, p->weights));
  p->reward.assign(p->mdp().sizes.rows(), 0.0);
  IRL_RETURN_IF_ERROR(ComputeReward(p->mdp(), p->weights, p->reward));
  return OptimalPolicy(p->mdp(), p->weights, &p->policy);
}

LearningOutcome Failed(Status status, LearningOutcome outcome) {
  outcome.status = status;
  outcome.metrics = LearningMetrics{kNan, kNan};
  return outcome;
}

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
  em.e_step = setup.e_step;
  em.m_step_method = setup.method;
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
  if (setup.method != MStepMethod::kAdaptiveExponentiatedGradient) {
    // One more M-step on its own, from the learned weights against the last E-step's marginals.
    StochasticMStepOptions sgd = em.stochastic;
    sgd.variant = setup.method == MStepMethod::kSgd         ? StochasticMStep::kSgd
                  : setup.method == MStepMethod::kSgdApprox ? StochasticMStep::kSgdApprox
                                                            : StochasticMStep::kSgdEmpirical;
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

std::uint64_t SeedStream(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + (stream + 1) * 0xD1B54A32D192ED03ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

const char* LearnerName(Learner learner) {
  switch (learner) {
    case Learner::kMaxEntDrop: return "maxent-drop";
    case Learner::kIrlStar: return "irl-star";
    case Learner::kHiddenDataEm: return "hdem-exact";
    case Learner::kMaxEntComplete: return "maxent";
  }
  return "unknown";
}

bool ParseLearner(const std::string& name, Learner* learner) {
  constexpr Learner kValues[] = {Learner::kMaxEntDrop, Learner::kIrlStar, Learner::kHiddenDataEm, Learner::kMaxEntComplete};
  return ParseByName(name, kValues, LearnerName, learner);
}

const char* IrlStarStartName(IrlStarStart start) { return start == IrlStarStart::kZero ? "zero" : "random"; }

bool ParseIrlStarStart(const std::string& name, IrlStarStart* start) {
  constexpr IrlStarStart kValues[] = {IrlStarStart::kZero, IrlStarStart::kRandom};
  return ParseByName(name, kValues, IrlStarStartName, start);
}

const char* ExpertKindName(ExpertKind expert) { return expert == ExpertKind::kOptimal ? "optimal" : "soft"; }

bool ParseExpertKind(const std::string& name, ExpertKind* expert) {
  constexpr ExpertKind kValues[] = {ExpertKind::kOptimal, ExpertKind::kSoft};
  return ParseByName(name, kValues, ExpertKindName, expert);
}

const char* L2MethodName(L2Method method) {
  switch (method) {
    case L2Method::kMaxEntDrop: return "maxent-drop";
    case L2Method::kIrlStar: return "irl-star";
    case L2Method::kHdemExact: return "hdem-exact";
    case L2Method::kHdemGibbs: return "hdem-gibbs";
  }
  return "unknown";
}

bool ParseL2Method(const std::string& name, L2Method* method) {
  constexpr L2Method kValues[] = {L2Method::kMaxEntDrop, L2Method::kIrlStar, L2Method::kHdemExact,
                                  L2Method::kHdemGibbs};
  return ParseByName(name, kValues, L2MethodName, method);
}

const char* FugitiveOcclusionName(FugitiveOcclusion occlusion) {
  switch (occlusion) {
    case FugitiveOcclusion::kNone: return "none";
    case FugitiveOcclusion::kLastColumn: return "last-column";
    case FugitiveOcclusion::kUav: return "uav";
  }
  return "unknown";
}

const char* EStepMethodName(EStepMethod method) {
  return host::LearnerNameOf(method).data();  // the registry's names are literals
}

bool ParseEStepMethod(const std::string& name, EStepMethod* method) {
  constexpr EStepMethod kValues[] = {EStepMethod::kEnumeration, EStepMethod::kForwardBackward, EStepMethod::kGibbs,
                                     EStepMethod::kBlockedGibbs, EStepMethod::kMultiStepBlockedGibbs};
  return ParseByName(name, kValues, EStepMethodName, method);
}

const char* MStepMethodName(MStepMethod method) {
  switch (method) {
    case MStepMethod::kAdaptiveExponentiatedGradient: return "aeg";
    case MStepMethod::kSgd: return "sgd";
    case MStepMethod::kSgdApprox: return "sgd-approx";
    case MStepMethod::kSgdEmpirical: return "sgd-empirical";
  }
  return "unknown";
}

bool ParseMStepMethod(const std::string& name, MStepMethod* method) {
  constexpr MStepMethod kValues[] = {MStepMethod::kAdaptiveExponentiatedGradient, MStepMethod::kSgd,
                                     MStepMethod::kSgdApprox, MStepMethod::kSgdEmpirical};
  return ParseByName(name, kValues, MStepMethodName, method);
}

const char* SgdPolicyName(SgdPolicy policy) {
  return policy == SgdPolicy::kStationary ? "stationary" : "time-indexed";
}

bool ParseSgdPolicy(const std::string& name, SgdPolicy* policy) {
  constexpr SgdPolicy kValues[] = {SgdPolicy::kTimeIndexed, SgdPolicy::kStationary};
  return ParseByName(name, kValues, SgdPolicyName, policy);
}

const char* SgdVisitationName(SgdVisitation visitation) {
  return visitation == SgdVisitation::kRecursive ? "recursive" : "carried";
}

bool ParseSgdVisitation(const std::string& name, SgdVisitation* visitation) {
  constexpr SgdVisitation kValues[] = {SgdVisitation::kCarried, SgdVisitation::kRecursive};
  return ParseByName(name, kValues, SgdVisitationName, visitation);
}

const char* RobotActionName(std::int32_t action) {
  switch (static_cast<RobotSortingAction>(action)) {
    case RobotSortingAction::kBin1Firm: return "bin1-firm";
    case RobotSortingAction::kBin1Soft: return "bin1-soft";
    case RobotSortingAction::kBin2Firm: return "bin2-firm";
    case RobotSortingAction::kBin2Soft: return "bin2-soft";
  }
  return "unknown";
}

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
Status LearnHiddenDataEmWithL2(const MdpView& mdp, const TrajectoryStorage& set, EStepMethod e_step, int restarts,
                               double l2, std::span<const std::uint8_t> candidates, int max_length,
                               std::uint64_t seed, std::uint64_t gibbs_seed, std::vector<double>* weights,
                               int* iterations, double* entropy) {
  HiddenDataEmOptions options;
  options.e_step = e_step;
  options.restarts = restarts;
  options.m_step.l2 = l2;
  options.hidden_candidates = candidates;
  options.seed = seed;
  options.gibbs.seed = gibbs_seed;
  const bool sampled = e_step != EStepMethod::kEnumeration && e_step != EStepMethod::kForwardBackward;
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
          setup.method == L2Method::kHdemExact ? EStepMethod::kForwardBackward : EStepMethod::kGibbs,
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
    status = LearnHiddenDataEmWithL2(mdp, *demonstrations, EStepMethod::kForwardBackward, setup.restarts, setup.l2,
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

// ---------------------------------------------------------------------------------------------

LearningOutcome RunFugitiveTrial(const FugitiveTrial& setup, std::uint64_t seed) {
  LearningOutcome outcome;
  if (setup.trajectories < 1 || setup.length < 1) return Failed(Status::kInvalidArgument, outcome);
  auto problem = std::make_unique<FugitiveProblem>();
  Status status = MakeFugitiveProblem(problem.get());
  if (status != Status::kOk) return Failed(status, outcome);
  const MdpView mdp = problem->mdp();
  const auto states = static_cast<std::size_t>(mdp.num_states());
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, problem->policy, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return Failed(status, outcome);
  }
  std::vector<std::uint8_t> hidden(states, 0);
  std::vector<std::uint8_t> observed(states, 1);
  std::vector<std::uint8_t> per_trajectory;  // UAV: one mask per trajectory
  switch (setup.occlusion) {
    case FugitiveOcclusion::kNone: break;
    case FugitiveOcclusion::kLastColumn:
      status = FugitiveLastColumnOcclusion(problem->options, hidden);
      if (status == Status::kOk) status = OccludeStates(hidden, *demonstrations);
      for (std::size_t s = 0; s < states; ++s) observed[s] = hidden[s] != 0 ? 0 : 1;
      break;
    case FugitiveOcclusion::kUav: {
      // One UAV position per trajectory (the same draws as OccludeFugitiveByUav), and the mask
      // of each kept, so that Hidden Data EM knows where the fugitive can be in each trajectory.
      Rng uav_rng(SeedStream(seed, 3));
      per_trajectory.assign(states * static_cast<std::size_t>(demonstrations->size()), 0);
      for (std::int32_t i = 0; i < demonstrations->size() && status == Status::kOk; ++i) {
        const std::span<std::uint8_t> mask =
            std::span<std::uint8_t>(per_trajectory).subspan(static_cast<std::size_t>(i) * states, states);
        status = SampleFugitiveUavOcclusion(problem->options, FugitiveUavOptions{}, uav_rng, mask);
        for (Step& step : demonstrations->MutableTrajectory(i)) {
          if (step.state != kHidden && mask[static_cast<std::size_t>(step.state)] != 0) step = Step{};
        }
      }
      break;
    }
  }
  if (status != Status::kOk) return Failed(status, outcome);
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);
  const bool fixed_mask = setup.occlusion != FugitiveOcclusion::kUav;
  const std::span<const std::uint8_t> obs = fixed_mask ? std::span<const std::uint8_t>(observed)
                                                       : std::span<const std::uint8_t>();
  const std::span<const std::uint8_t> candidates =
      setup.occlusion == FugitiveOcclusion::kLastColumn ? std::span<const std::uint8_t>(hidden)
      : setup.occlusion == FugitiveOcclusion::kUav      ? std::span<const std::uint8_t>(per_trajectory)
                                                        : std::span<const std::uint8_t>();
  const Stopwatch clock;
  switch (setup.learner) {
    case Learner::kMaxEntDrop:
      status = LearnMaxEnt(mdp, *demonstrations, HiddenSteps::kDropHidden, setup.length, &outcome.weights,
                           &outcome.iterations, setup.l2);
      break;
    case Learner::kMaxEntComplete:
      status = LearnMaxEnt(mdp, *demonstrations, HiddenSteps::kRequireComplete, setup.length, &outcome.weights,
                           &outcome.iterations, setup.l2);
      break;
    case Learner::kIrlStar:
      status = LearnIrlStar(mdp, *demonstrations, obs, setup.length, 0, setup.irl_star_start, SeedStream(seed, 4), &outcome.weights,
                            &outcome.iterations);
      break;
    case Learner::kHiddenDataEm:
      status = LearnHiddenDataEm(mdp, *demonstrations, candidates, setup.length, SeedStream(seed, 4),
                                 &outcome.weights, &outcome.iterations, setup.l2, setup.em_shortcut);
      break;
  }
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return Failed(status, outcome);
  if ((status = Score(mdp, problem->reward, outcome.weights, &outcome.metrics)) != Status::kOk) {
    return Failed(status, outcome);
  }
  return outcome;
}

// ---------------------------------------------------------------------------------------------

EStepTimingOutcome RunEStepTimingTrial(const EStepTimingTrial& setup, std::uint64_t seed) {
  EStepTimingOutcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.seconds = kNan;
    outcome.e_step_seconds = kNan;
    outcome.metrics = LearningMetrics{kNan, kNan};
    return outcome;
  };
  if (setup.trajectories < 1 || setup.length < 1 || setup.em_iterations < 1 ||
      !(setup.hide_probability >= 0.0 && setup.hide_probability <= 1.0)) {
    return fail(Status::kInvalidArgument);
  }
  auto problem = std::make_unique<FugitiveProblem>();
  Status status = MakeFugitiveProblem(problem.get());
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = problem->mdp();
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, problem->policy, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return fail(status);
  }
  Rng occlusion_rng(SeedStream(seed, 3));
  const double pairs = static_cast<double>(mdp.num_states()) * static_cast<double>(mdp.num_actions());
  for (std::int32_t i = 0; i < demonstrations->size(); ++i) {
    int hidden = 0;
    for (Step& x : demonstrations->MutableTrajectory(i)) {
      if (occlusion_rng.NextDouble() < setup.hide_probability) {
        x = Step{};
        ++hidden;
      }
    }
    outcome.completions += std::pow(pairs, hidden);
  }
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);

  const int length = setup.length;
  const std::int32_t steps = demonstrations->total_steps();
  const GibbsOptions gibbs_defaults;
  Memory memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, length, steps, gibbs_defaults.block_length));
  HiddenDataEmWorkspace workspace;
  if ((status = workspace.Create(memory.arena(), mdp.sizes, length, steps, gibbs_defaults.block_length)) !=
      Status::kOk) {
    return fail(status);
  }
  HiddenDataEmOptions options;
  options.e_step = setup.method;
  options.restarts = 1;
  options.max_iterations = setup.em_iterations;
  options.weight_tolerance = 0.0;  // a fixed number of iterations
  options.seed = SeedStream(seed, 4);
  options.gibbs.seed = SeedStream(seed, 5);
  options.max_completions = setup.max_completions;
  options.deadline = platform::DeadlineAfterSeconds(setup.time_limit_seconds);
  std::vector<double> weights(kFugitiveFeatures, 0.0);
  HiddenDataEmSummary summary;
  const Stopwatch clock;
  status = SolveHiddenDataEm(mdp, *demonstrations, options, workspace, weights, &summary);
  const double seconds = clock.Seconds();
  outcome.em_iterations = summary.iterations;
  if (status == Status::kCapacityExceeded && setup.method == EStepMethod::kEnumeration) {
    outcome.cap = "size";
    return fail(status);
  }
  if (status != Status::kOk) return fail(status);
  outcome.seconds = seconds;
  if (summary.termination == Termination::kDeadline) {
    outcome.cap = "time";
    outcome.e_step_seconds = kNan;
  } else {
    // One more E-step at the learned weights, on its own: the policy SolveHiddenDataEm left.
    EStepModel model;
    model.policy = std::span<const double>(workspace.maxent.policy).first(mdp.sizes.rows() * static_cast<std::size_t>(length));
    EStepOutput out;
    out.stats = &workspace.stats;
    const Stopwatch e_clock;
    switch (setup.method) {
      case EStepMethod::kEnumeration:
        status = ExpectationByEnumeration(mdp, *demonstrations, model, setup.max_completions, workspace.e_step, out);
        break;
      case EStepMethod::kForwardBackward:
        status = ExpectationByForwardBackward(mdp, *demonstrations, model, workspace.e_step, out);
        break;
      case EStepMethod::kGibbs:
      case EStepMethod::kBlockedGibbs:
      case EStepMethod::kMultiStepBlockedGibbs: {
        GibbsOptions gibbs = options.gibbs;
        gibbs.sampler = setup.method == EStepMethod::kGibbs          ? GibbsSampler::kGibbs
                        : setup.method == EStepMethod::kBlockedGibbs ? GibbsSampler::kBlocked
                                                                     : GibbsSampler::kMultiStepBlocked;
        GibbsSummary gibbs_summary;
        status = ExpectationByGibbs(mdp, *demonstrations, model, gibbs, workspace.gibbs, out, &gibbs_summary);
        outcome.gibbs_draws = gibbs_summary.node_draws;
        break;
      }
    }
    outcome.e_step_seconds = e_clock.Seconds();
    if (status != Status::kOk) return fail(status);
  }
  if ((status = Score(mdp, problem->reward, weights, &outcome.metrics)) != Status::kOk) return fail(status);
  return outcome;
}

// ---------------------------------------------------------------------------------------------

BallSortingOutcome RunBallSortingTrial(const BallSortingTrial& setup, std::uint64_t seed) {
  BallSortingOutcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.expected = BallSortingScore{kNan, kNan, kNan, kNan};
    outcome.simulated = BallSortingScore{kNan, kNan, kNan, kNan};
    return outcome;
  };
  const BallSortingExpertOptions expert;
  HumanDemonstrationOptions human;
  human.balls_per_type = setup.balls_per_type;
  auto observed = std::make_unique<Demonstrations>();
  auto complete = std::make_unique<Demonstrations>();
  Rng human_rng(SeedStream(seed, 2));
  Status status = GenerateHumanDemonstrations(expert, human, human_rng, *observed, complete.get());
  if (status != Status::kOk) return fail(status);
  // The learner's model of the human: durations counted from the complete demonstrations.
  BallSortingTimeTable times;
  if ((status = EstimateBallSortingTimeTable(*complete, setup.duration_pseudo_count, times)) != Status::kOk) {
    return fail(status);
  }
  auto storage = std::make_unique<BallSortingExpertMdp>();
  if ((status = BuildBallSortingExpertMdp(expert, times, *storage)) != Status::kOk) return fail(status);
  const MdpView mdp = storage->view();
  constexpr int kLength = kBallSortingDemonstrationSteps;
  std::vector<double> weights;
  int iterations = 0;
  const Stopwatch clock;
  switch (setup.learner) {
    case Learner::kMaxEntDrop:
      status = LearnMaxEnt(mdp, *observed, HiddenSteps::kDropHidden, kLength, &weights, &iterations);
      break;
    case Learner::kMaxEntComplete:
      status = LearnMaxEnt(mdp, *complete, HiddenSteps::kRequireComplete, kLength, &weights, &iterations);
      break;
    case Learner::kIrlStar:
      status = LearnIrlStar(mdp, *observed, {}, kLength, setup.irl_star_evaluations, setup.irl_star_start,
                            SeedStream(seed, 4), &weights, &iterations);
      break;
    case Learner::kHiddenDataEm:
      status = LearnHiddenDataEm(mdp, *observed, {}, kLength, SeedStream(seed, 4), &weights, &iterations);
      break;
  }
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return fail(status);
  for (std::size_t f = 0; f < outcome.weights.size(); ++f) outcome.weights[f] = weights[f];
  // Transfer to the robot and score its optimal policy.
  auto robot = std::make_unique<BallSortingRobotMdp>();
  if ((status = BuildBallSortingRobotMdp(BallSortingRobotOptions{}, *robot)) != Status::kOk) return fail(status);
  std::vector<double> robot_weights(kBallSortingRobotFeatures);
  if ((status = BallSortingRobotWeights(weights, robot_weights)) != Status::kOk) return fail(status);
  std::vector<std::int32_t> policy;
  if ((status = OptimalPolicy(robot->view(), robot_weights, &policy)) != Status::kOk) return fail(status);
  for (std::size_t type = 0; type < outcome.robot_actions.size(); ++type) outcome.robot_actions[type] = policy[type];
  if ((status = ScoreRobotSortingPolicy(robot->view(), policy, setup.balls_per_type, &outcome.expected)) !=
      Status::kOk) {
    return fail(status);
  }
  Rng robot_rng(SeedStream(seed, 5));
  if ((status = SimulateRobotSorting(robot->view(), policy, setup.balls_per_type, robot_rng, &outcome.simulated)) !=
      Status::kOk) {
    return fail(status);
  }
  return outcome;
}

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

// ---------------------------------------------------------------------------------------------
// R16, R17, R18
// ---------------------------------------------------------------------------------------------

namespace {

using PatrolTransitionModel = TransitionFeatures<kPatrolStates, kPatrolActions>;
/// Room for Eq. 5.6's rows under any error model but Uniform: the intended outcome and the
/// (possibly repeated) outcomes of the other actions.
using PatrolLearnedMdp = FixedMdp<kPatrolStates, kPatrolActions, 8, kPatrolFeatures>;

/// Up to 64 000 steps: R18's exploration visits every state-action tens of times.
using ExplorationData = FixedTrajectories<640, 64000>;

constexpr std::uint64_t kStreamPatrolI = 1;
constexpr std::uint64_t kStreamPatrolJ = 2;
constexpr std::uint64_t kStreamTruth = 3;
constexpr std::uint64_t kStreamExplore = 4;

/// The patrol transition model of `program`: psi = PatrolIntendedNext, xi = the program's sets.
Status BuildPatrolModel(PatrolFeatureProgram program, PatrolTransitionModel& model) {
  IRL_RETURN_IF_ERROR(model.Reset(kPatrolStates, kPatrolActions, PatrolFeatureProgramFeatures(program)));
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const auto action = static_cast<PatrolAction>(a);
      IRL_RETURN_IF_ERROR(model.Set(s, a, PatrolIntendedNext(s, action), PatrolFeatureProgramMask(program, s, action)));
    }
  }
  return Status::kOk;
}

/// The patrol MDP (true reward features) and the positions of its states.
struct PatrolWorld {
  std::unique_ptr<PatrolMdp> base = std::make_unique<PatrolMdp>();
  std::vector<double> positions = std::vector<double>(2 * static_cast<std::size_t>(kPatrolStates));
  PatrolOptions options{};
  Status Build() {
    IRL_RETURN_IF_ERROR(BuildPatrolMdp(options, *base));
    return PatrolStatePositions(options, positions);
  }
  [[nodiscard]] StatePositions Positions() const { return StatePositions{positions, kPatrolNearbyRadius}; }
};

/// The optimal policy of `weights` that mixes uniformly over the actions whose Q is within
/// 1e-9 (relative) of the best: on the patrol map a turn-around can start with Left or with
/// Right at equal value when both wheels are sound, and a deterministic tie-break would make
/// the patroller always turn the same way, so that one turn is seen three times as often as the
/// other. Rows of S x A probabilities.
Status TiedOptimalPolicy(const MdpView& mdp, std::span<const double> weights, std::vector<double>* policy) {
  std::vector<double> reward(mdp.sizes.rows());
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, reward));
  std::vector<double> scratch(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> values(scratch.size());
  std::vector<std::int32_t> greedy(scratch.size(), 0);
  ValueIterationWorkspace workspace;
  workspace.next_values = scratch;
  IRL_RETURN_IF_ERROR(SolveValueIteration(mdp, reward, {}, workspace, values, greedy, nullptr));
  policy->assign(mdp.sizes.rows(), 0.0);
  std::vector<double> q(static_cast<std::size_t>(mdp.num_actions()));
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    double best = -std::numeric_limits<double>::infinity();
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const auto row = mdp.Row(s, a);
      double value = -std::numeric_limits<double>::infinity();
      if (mdp.SuccessorCount(s, a) > 0) {
        value = 0.0;
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          value += mdp.Probability(s, a, k) * values[static_cast<std::size_t>(mdp.Next(s, a, k))];
        }
        value = reward[row] + mdp.discount * value;
      }
      q[static_cast<std::size_t>(a)] = value;
      best = value > best ? value : best;
    }
    int ties = 0;
    const double tolerance = 1e-9 * (1.0 + std::fabs(best));
    for (const double v : q) ties += v >= best - tolerance ? 1 : 0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (q[static_cast<std::size_t>(a)] >= best - tolerance) (*policy)[mdp.Row(s, a)] = 1.0 / ties;
    }
  }
  return Status::kOk;
}

/// Simulates one patroller with true feature probabilities `truth` (Stop error model), follows
/// its optimal policy, hides the unseen cells and learns from what is left.
Status ObservePatroller(const PatrolWorld& world, const PatrolTransitionModel& model,
                        std::span<const double> truth, const PatrolWheelTrial& setup, std::uint64_t seed,
                        PatrollerEstimate* estimate, double* seconds) {
  auto real = std::make_unique<PatrolLearnedMdp>();
  IRL_RETURN_IF_ERROR(BuildTransitionFunction(world.base->view(), model, truth, ErrorModel::kStop,
                                              world.Positions(), 8, *real));
  std::vector<double> weights(kPatrolTrueWeights.begin(), kPatrolTrueWeights.end());
  std::vector<double> policy;
  IRL_RETURN_IF_ERROR(TiedOptimalPolicy(real->view(), weights, &policy));
  auto demonstrations = std::make_unique<Demonstrations>();
  {
    const MdpView mdp = real->view();
    Memory memory(SamplingWorkspace::Bytes(mdp.sizes));
    SamplingWorkspace sampling;
    IRL_RETURN_IF_ERROR(sampling.Create(memory.arena(), mdp.sizes));
    IRL_RETURN_IF_ERROR(PrepareSampling(mdp, policy, {}, sampling));
    Rng rng(seed);
    IRL_RETURN_IF_ERROR(SampleTrajectories(mdp, sampling, setup.trajectories, setup.length, rng, *demonstrations));
  }
  std::vector<std::uint8_t> hidden(static_cast<std::size_t>(kPatrolStates), 0);
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    hidden[static_cast<std::size_t>(s)] = PatrolCellOf(s) < setup.first_visible_cell ? 1 : 0;
  }
  IRL_RETURN_IF_ERROR(OccludeStates(hidden, *demonstrations));

  const Stopwatch clock;
  std::array<FeatureConstraint, kPatrolActions> constraints{};
  ObservedTransitionCounts counts;
  IRL_RETURN_IF_ERROR(CountFeatureConstraints(model, *demonstrations, constraints, &counts));
  const std::span<const FeatureConstraint> used(constraints.data(), static_cast<std::size_t>(counts.constraints));
  Memory memory(ExactFeatureSolverWorkspace::Bytes(kPatrolTransitionFeatures, kPatrolActions));
  ExactFeatureSolverWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), kPatrolTransitionFeatures, kPatrolActions));
  IRL_RETURN_IF_ERROR(SolveFeatureProbabilitiesExact(used, kPatrolTransitionFeatures, ExactFeatureSolverOptions{},
                                                     workspace, estimate->probabilities, nullptr));
  ErrorModelSelection selection;
  IRL_RETURN_IF_ERROR(ChooseErrorModel(model, *demonstrations, world.Positions(), &selection));
  *seconds += clock.Seconds();
  estimate->error_model = selection.best;
  estimate->transitions = counts.transitions;
  estimate->unintended = selection.unintended_transitions;
  estimate->constraints = counts.constraints;
  return Status::kOk;
}

}  // namespace

const char* ErrorModelField(ErrorModel model) {
  return host::NameOf(model).data();  // the registry's names are literals
}

PatrolWheelOutcome RunPatrolWheelTrial(const PatrolWheelTrial& setup, std::uint64_t seed) {
  PatrolWheelOutcome outcome;
  PatrolWorld world;
  auto model = std::make_unique<PatrolTransitionModel>();
  Status status = world.Build();
  if (status == Status::kOk) status = BuildPatrolModel(PatrolFeatureProgram::kPerAction, *model);
  const std::array<double, kPatrolTransitionFeatures> truth_i = {setup.healthy, setup.healthy, setup.healthy,
                                                                 setup.floor};
  std::array<double, kPatrolTransitionFeatures> truth_j = truth_i;
  if (setup.damaged) truth_j[static_cast<std::size_t>(PatrolTransitionFeature::kLeftWheel)] = setup.damaged_left_wheel;
  if (status == Status::kOk) {
    status = ObservePatroller(world, *model, truth_i, setup, SeedStream(seed, kStreamPatrolI), &outcome.i,
                              &outcome.seconds);
  }
  if (status == Status::kOk) {
    status = ObservePatroller(world, *model, truth_j, setup, SeedStream(seed, kStreamPatrolJ), &outcome.j,
                              &outcome.seconds);
  }
  outcome.status = status;
  return outcome;
}

std::string FeatureProgramName(PatrolFeatureProgram program) {
  return std::to_string(PatrolFeatureProgramConstraints(program));
}

bool ParseFeatureProgram(const std::string& name, PatrolFeatureProgram* program) {
  for (std::int32_t k = 0; k < kPatrolFeaturePrograms; ++k) {
    const auto p = static_cast<PatrolFeatureProgram>(k);
    if (name == FeatureProgramName(p)) {
      *program = p;
      return true;
    }
  }
  return false;
}

SolverAgreementOutcome RunSolverAgreementTrial(const SolverAgreementTrial& setup, std::uint64_t seed) {
  SolverAgreementOutcome outcome;
  const auto fail = [&outcome](Status s) {
    outcome.status = s;
    return outcome;
  };
  PatrolWorld world;
  auto model = std::make_unique<PatrolTransitionModel>();
  Status status = world.Build();
  if (status == Status::kOk) status = BuildPatrolModel(setup.program, *model);
  if (status != Status::kOk) return fail(status);
  const std::int32_t features = PatrolFeatureProgramFeatures(setup.program);
  outcome.features = features;
  Rng truth_rng(SeedStream(seed, kStreamTruth));
  std::vector<double> truth(static_cast<std::size_t>(features));
  for (double& p : truth) p = setup.low + (setup.high - setup.low) * truth_rng.NextDouble();
  auto real = std::make_unique<PatrolLearnedMdp>();
  status = BuildTransitionFunction(world.base->view(), *model, truth, ErrorModel::kOtherActions, world.Positions(),
                                   8, *real);
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = real->view();
  std::vector<double> uniform(mdp.sizes.rows(), 1.0 / static_cast<double>(kPatrolActions));
  auto demonstrations = std::make_unique<ExplorationData>();
  {
    Memory memory(SamplingWorkspace::Bytes(mdp.sizes));
    SamplingWorkspace sampling;
    if ((status = sampling.Create(memory.arena(), mdp.sizes)) != Status::kOk) return fail(status);
    if ((status = PrepareSampling(mdp, uniform, {}, sampling)) != Status::kOk) return fail(status);
    Rng rng(SeedStream(seed, kStreamExplore));
    status = SampleTrajectories(mdp, sampling, setup.trajectories, setup.length, rng, *demonstrations);
    if (status != Status::kOk) return fail(status);
  }
  const std::int32_t capacity = PatrolFeatureProgramConstraints(setup.program);
  std::vector<FeatureConstraint> constraints(static_cast<std::size_t>(capacity));
  ObservedTransitionCounts counts;
  if ((status = CountFeatureConstraints(*model, *demonstrations, constraints, &counts)) != Status::kOk) {
    return fail(status);
  }
  outcome.constraints = counts.constraints;
  outcome.transitions = counts.transitions;
  const std::span<const FeatureConstraint> used(constraints.data(), static_cast<std::size_t>(counts.constraints));

  Memory memory(ExactFeatureSolverWorkspace::Bytes(features, capacity) +
                BernsteinFeatureSolverWorkspace::Bytes(features, capacity));
  ExactFeatureSolverWorkspace exact;
  BernsteinFeatureSolverWorkspace bernstein;
  if ((status = exact.Create(memory.arena(), features, capacity)) != Status::kOk) return fail(status);
  if ((status = bernstein.Create(memory.arena(), features, capacity)) != Status::kOk) return fail(status);
  std::vector<double> p_exact(static_cast<std::size_t>(features));
  std::vector<double> p_bernstein(p_exact.size());
  FeatureProbabilitySummary exact_summary;
  FeatureProbabilitySummary bernstein_summary;
  const int repeats = setup.repeats > 0 ? setup.repeats : 1;
  ExactFeatureSolverOptions bernstein_box;  // the same program as the Bernstein solver's
  bernstein_box.lower_bound = 0.5;
  {
    const Stopwatch clock;
    for (int r = 0; r < repeats && status == Status::kOk; ++r) {
      status = SolveFeatureProbabilitiesExact(used, features, bernstein_box, exact, p_exact, &exact_summary);
    }
    outcome.exact_seconds = clock.Seconds() / repeats;
  }
  if (status != Status::kOk) return fail(status);
  std::vector<double> p_full(p_exact.size());
  if ((status = SolveFeatureProbabilitiesExact(used, features, ExactFeatureSolverOptions{}, exact, p_full, nullptr)) !=
      Status::kOk) {
    return fail(status);
  }
  {
    const Stopwatch clock;
    for (int r = 0; r < repeats && status == Status::kOk; ++r) {
      status = SolveFeatureProbabilitiesBernstein(used, features, BernsteinFeatureSolverOptions{}, bernstein,
                                                  p_bernstein, &bernstein_summary);
    }
    outcome.bernstein_seconds = clock.Seconds() / repeats;
  }
  if (status != Status::kOk) return fail(status);
  outcome.bernstein_iterations = bernstein_summary.iterations;
  double difference = 0.0, exact_error = 0.0, bernstein_error = 0.0, full_difference = 0.0, full_error = 0.0;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    difference += std::fabs(p_exact[f] - p_bernstein[f]);
    exact_error += std::fabs(p_exact[f] - truth[f]);
    bernstein_error += std::fabs(p_bernstein[f] - truth[f]);
    full_difference += std::fabs(p_full[f] - p_bernstein[f]);
    full_error += std::fabs(p_full[f] - truth[f]);
  }
  const auto n = static_cast<double>(truth.size());
  outcome.full_range_difference = full_difference / n;
  outcome.full_range_truth_error = full_error / n;
  outcome.mean_abs_difference = difference / n;
  outcome.exact_truth_error = exact_error / n;
  outcome.bernstein_truth_error = bernstein_error / n;
  outcome.exact_residual = exact_summary.constraint_residual;
  outcome.bernstein_residual = bernstein_summary.constraint_residual;
  return outcome;
}

}  // namespace irl::experiments
