#pragma once
// The trial functions' shared helpers (internal to bench/experiments): memory, clocks, the
// random-MDP and fugitive problems, sampling, and the learners as the trials run them. Each
// experiment's trials live in a file of their own (trials_*.cpp); names.cpp spells their names.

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

/// Sets *out to the value among `values` whose name_of() is `name`; false if none is. Names are
/// the learner registry's (irl/host/learners.hpp) where it has them, hyphenated like the `irl`
/// program's elsewhere; a '_' in `name` is read as '-', as older result files spell them.
template <class E, std::size_t N, class NameOf>
inline bool ParseByName(std::string name, const E (&values)[N], NameOf name_of, E* out) {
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
inline Status OptimalPolicy(const MdpView& mdp, std::span<const double> weights, std::vector<std::int32_t>* policy) {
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
inline Status Score(const MdpView& mdp, std::span<const double> true_reward, std::span<const double> weights,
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
inline Status SamplePolicy(const MdpView& mdp, std::span<const double> policy, int count, int length, Rng& rng,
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
inline Status SampleExpert(const MdpView& mdp, const std::vector<std::int32_t>& policy, int count, int length, Rng& rng,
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
inline Status MakeRandomMdpProblem(std::uint64_t seed, RandomMdpProblem* p) {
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
inline void R2Occlusion(std::uint64_t seed, int states, int count, std::vector<std::uint8_t>* hidden,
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

inline void CountSteps(const TrajectoryStorage& set, int* total, int* hidden) {
  *total = set.total_steps();
  *hidden = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (const Step& x : set.Trajectory(i)) *hidden += x.state_observed() ? 0 : 1;
  }
}

/// MaxEnt IRL from zero weights on the statistics of `set` under `hidden`, with MaxEntOptions'
/// defaults but for the L2 weight `l2`. If `dual` is not null it receives the unregularised
/// dual at the learned weights.
inline Status LearnMaxEnt(const MdpView& mdp, const TrajectoryStorage& set, HiddenSteps hidden, int max_length,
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
inline Status LearnIrlStar(const MdpView& mdp, const TrajectoryStorage& set, std::span<const std::uint8_t> observed,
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
inline Status LearnHiddenDataEm(const MdpView& mdp, const TrajectoryStorage& set, std::span<const std::uint8_t> candidates,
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

inline Status MakeFugitiveProblem(FugitiveProblem* p) {
  IRL_RETURN_IF_ERROR(BuildFugitiveMdp(p->options, p->storage));
  p->weights.assign(kFugitiveFeatures, 0.0);
  IRL_RETURN_IF_ERROR(FugitiveTrueWeights(p->options, p->weights));
  p->reward.assign(p->mdp().sizes.rows(), 0.0);
  IRL_RETURN_IF_ERROR(ComputeReward(p->mdp(), p->weights, p->reward));
  return OptimalPolicy(p->mdp(), p->weights, &p->policy);
}

inline LearningOutcome Failed(Status status, LearningOutcome outcome) {
  outcome.status = status;
  outcome.metrics = LearningMetrics{kNan, kNan};
  return outcome;
}

}  // namespace irl::experiments
