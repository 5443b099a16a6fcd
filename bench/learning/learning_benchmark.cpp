// Learners against the occlusion issue's speed goals:
//  - the forward-backward exact E-step on the fugitive grid, 10 trajectories of length 6 with
//    random occlusion (goal: under 100 microseconds);
//  - integer-sampled Gibbs node draws on the 124-state patrol MDP (irl/domains/patrol.hpp; goal:
//    20 million node samples per second), beside floating-point draws;
//  - a full MaxEnt IRL solve on a 25 x 4 random MDP from 10 trajectories of length 10
//    (goal: under 5 ms);
//  - the stochastic M-steps of section 6.3.2 by trajectory length (R9, Fig. 7.14).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace {

struct Buffer {
  explicit Buffer(std::size_t bytes) : memory(bytes), arena(memory.data(), memory.size()) {}
  std::vector<std::byte> memory;
  irl::Arena arena;
};

/// Samples `count` trajectories of `length` from the optimal policy of `reward`.
bool SampleOptimal(const irl::MdpView& mdp, const std::vector<double>& reward, int count, int length,
                   std::uint64_t seed, irl::TrajectoryStorage& set) {
  Buffer b(1 << 22);
  irl::ValueIterationWorkspace vw;
  irl::SamplingWorkspace sw;
  if (vw.Create(b.arena, mdp.num_states()) != irl::Status::kOk) return false;
  if (sw.Create(b.arena, mdp.sizes) != irl::Status::kOk) return false;
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states())), pi(mdp.sizes.rows());
  std::vector<std::int32_t> policy(static_cast<std::size_t>(mdp.num_states()));
  if (irl::SolveValueIteration(mdp, reward, {}, vw, v, policy, nullptr) != irl::Status::kOk) return false;
  if (irl::DeterministicToStochastic(mdp, policy, pi) != irl::Status::kOk) return false;
  if (irl::PrepareSampling(mdp, pi, {}, sw) != irl::Status::kOk) return false;
  irl::Rng rng(seed);
  return irl::SampleTrajectories(mdp, sw, count, length, rng, set) == irl::Status::kOk;
}

/// Soft time-indexed policy of `weights` over `horizon` steps.
std::vector<double> SoftPolicy(const irl::MdpView& mdp, std::span<const double> weights, int horizon) {
  Buffer b(1 << 22);
  irl::SoftValueIterationWorkspace w;
  std::vector<double> reward(mdp.sizes.rows()), v(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> pi(mdp.sizes.rows() * static_cast<std::size_t>(horizon));
  if (w.Create(b.arena, mdp.num_states(), mdp.num_actions()) != irl::Status::kOk) return {};
  if (irl::ComputeReward(mdp, weights, reward) != irl::Status::kOk) return {};
  if (irl::SolveFiniteHorizonSoftValueIteration(mdp, reward, horizon, 1.0, w, v, pi) != irl::Status::kOk) return {};
  return pi;
}

void HideRandomly(irl::TrajectoryStorage& set, double rate, std::uint64_t seed) {
  irl::Rng rng(seed);
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (irl::Step& x : set.MutableTrajectory(i)) {
      if (rng.NextDouble() < rate) x = irl::Step{};
    }
  }
}

void BM_ForwardBackwardEStepFugitive(benchmark::State& state) {
  auto mdp_storage = std::make_unique<irl::FixedMdp<irl::kFugitiveDefaultStates, irl::kFugitiveActions,
                                                    irl::kFugitiveSuccessors, irl::kFugitiveFeatures>>();
  irl::FugitiveOptions options;
  if (irl::BuildFugitiveMdp(options, *mdp_storage) != irl::Status::kOk) {
    state.SkipWithError("fugitive MDP");
    return;
  }
  const irl::MdpView mdp = mdp_storage->view();
  std::vector<double> reward(mdp.sizes.rows());
  if (irl::ComputeReward(mdp, options.true_weights, reward) != irl::Status::kOk) state.SkipWithError("reward");
  irl::FixedTrajectories<10, 60> demos;
  if (!SampleOptimal(mdp, reward, 10, 6, 7, demos)) state.SkipWithError("sampling");
  HideRandomly(demos, 0.4, 8);
  const std::vector<double> pi = SoftPolicy(mdp, options.true_weights, 6);
  Buffer b(1 << 20);
  irl::EStepWorkspace w;
  irl::DemonstrationStatistics stats;
  if (w.Create(b.arena, mdp.sizes, 6) != irl::Status::kOk || stats.Create(b.arena, mdp.sizes, 6) != irl::Status::kOk) {
    state.SkipWithError("workspace");
  }
  irl::EStepModel model;
  model.policy = pi;
  for (auto _ : state) {
    irl::EStepOutput out;
    out.stats = &stats;
    const irl::Status s = irl::ExpectationByForwardBackward(mdp, demos, model, w, out);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(stats.feature_counts.data());
  }
  state.counters["e_steps_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                            benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ForwardBackwardEStepFugitive);

void BM_GibbsNodeDraws(benchmark::State& state) {
  const auto arithmetic = static_cast<irl::DrawArithmetic>(state.range(0));
  const auto sampler = static_cast<irl::GibbsSampler>(state.range(1));
  auto mdp_storage = std::make_unique<
      irl::FixedMdp<irl::kPatrolStates, irl::kPatrolActions, irl::kPatrolSuccessors, irl::kPatrolFeatures>>();
  irl::PatrolOptions options;
  if (irl::BuildPatrolMdp(options, *mdp_storage) != irl::Status::kOk) state.SkipWithError("patrol mdp");
  const std::vector<double> weights(options.true_weights.begin(), options.true_weights.end());
  const irl::MdpView mdp = mdp_storage->view();
  std::vector<double> reward(mdp.sizes.rows());
  if (irl::ComputeReward(mdp, weights, reward) != irl::Status::kOk) state.SkipWithError("reward");
  auto demos = std::make_unique<irl::FixedTrajectories<2, 200>>();
  if (!SampleOptimal(mdp, reward, 2, 100, 9, *demos)) state.SkipWithError("sampling");
  HideRandomly(*demos, 0.5, 10);
  const std::vector<double> pi = SoftPolicy(mdp, weights, 100);
  Buffer b(1 << 24);
  irl::GibbsWorkspace w;
  irl::DemonstrationStatistics stats;
  if (w.Create(b.arena, mdp.sizes, demos->total_steps(), 100, 3) != irl::Status::kOk ||
      stats.Create(b.arena, mdp.sizes, 100) != irl::Status::kOk) {
    state.SkipWithError("workspace");
  }
  irl::EStepModel model;
  model.policy = pi;
  irl::GibbsOptions gibbs;
  gibbs.sampler = sampler;
  gibbs.arithmetic = arithmetic;
  gibbs.tolerance = 0.0;
  gibbs.max_chains = 1;
  gibbs.max_samples = 200;
  gibbs.burn_in = 0;
  std::uint64_t draws = 0;
  for (auto _ : state) {
    irl::EStepOutput out;
    out.stats = &stats;
    irl::GibbsSummary summary;
    const irl::Status s = irl::ExpectationByGibbs(mdp, *demos, model, gibbs, w, out, &summary);
    benchmark::DoNotOptimize(s);
    draws += summary.node_draws;
  }
  state.counters["node_samples_per_second"] = benchmark::Counter(static_cast<double>(draws), benchmark::Counter::kIsRate);
}
// Args: arithmetic (0 integer, 1 float), sampler (0 Gibbs, 1 Blocked).
BENCHMARK(BM_GibbsNodeDraws)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond);

/// The 25 x 4 random MDP (seed 11) of the MaxEnt and stochastic M-step benchmarks and its
/// true reward; marks the benchmark failed if it cannot be built.
struct Random25x4 {
  explicit Random25x4(benchmark::State& state) {
    irl::RandomMdpOptions options;
    options.states = 25;
    std::vector<double> weights(4);
    irl::Rng rng(11);
    reward.resize(static_cast<std::size_t>(options.states) * 4);
    if (irl::GenerateRandomMdp(options, rng, *storage, weights) != irl::Status::kOk ||
        irl::ComputeReward(storage->view(), weights, reward) != irl::Status::kOk) {
      state.SkipWithError("random MDP");
    }
  }
  std::unique_ptr<irl::FixedMdp<25, 4, 3, 4>> storage = std::make_unique<irl::FixedMdp<25, 4, 3, 4>>();
  std::vector<double> reward;
};

void BM_MaxEntSolveRandom25x4(benchmark::State& state) {
  const Random25x4 problem(state);
  const irl::MdpView mdp = problem.storage->view();
  const std::vector<double>& reward = problem.reward;
  irl::FixedTrajectories<10, 100> demos;
  if (!SampleOptimal(mdp, reward, 10, 10, 12, demos)) state.SkipWithError("sampling");
  Buffer b(1 << 20);
  irl::DemonstrationStatistics stats;
  irl::MaxEntWorkspace w;
  if (stats.Create(b.arena, mdp.sizes, 10) != irl::Status::kOk || w.Create(b.arena, mdp.sizes, 10) != irl::Status::kOk) {
    state.SkipWithError("workspace");
  }
  irl::MaxEntOptions maxent;  // the defaults but for the optimiser and the prior
  maxent.method =
      state.range(0) == 1 ? irl::MaxEntOptimizer::kLbfgs : irl::MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  maxent.l2 = static_cast<double>(state.range(1));
  int iterations = 0;
  int evaluations = 0;
  for (auto _ : state) {
    if (irl::ComputeDemonstrationStatistics(mdp, demos, irl::HiddenSteps::kRequireComplete, 1.0, stats) !=
        irl::Status::kOk) {
      state.SkipWithError("statistics");
      break;
    }
    std::vector<double> theta(4, 0.0);
    irl::OptimizerSummary summary;
    const irl::Status s = irl::SolveMaxEnt(mdp, stats, maxent, w, theta, &summary);
    benchmark::DoNotOptimize(s);
    iterations = summary.iterations;
    evaluations = summary.evaluations;
  }
  state.counters["iterations"] = iterations;
  state.counters["dual_evaluations"] = evaluations;
  state.counters["solves_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                           benchmark::Counter::kIsRate);
}
// Args: the core optimiser (0 adaptive exponentiated gradient, 1 L-BFGS, the default) and the
// prior's precision (0, or 3, the default). The demonstrations are an optimal expert's, whose
// unregularised dual has no minimum. Goal: under 5 ms.
BENCHMARK(BM_MaxEntSolveRandom25x4)
    ->ArgNames({"lbfgs", "l2"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 3})
    ->Args({1, 3})
    ->Unit(benchmark::kMillisecond);

// One stochastic M-step (2,000 updates) on a 25 x 4 random MDP against the step marginals of 10
// complete trajectories of `length` steps (R9, Fig. 7.14). Args: variant (0 SGD with mu_t
// recomputed from mu_0 at every update, as the dissertation computes it; 1 SGD carrying mu_{t-1}
// forward; 2 SGD-Approx; 3 SGD-Empirical), the length, and the policy (0 time-indexed, the
// library's default; 1 the dissertation's stationary soft-max policy). Counters per M-step:
// push-forwards of the state distribution, soft Bellman sweeps to refresh the policy, and
// updates per second.
void BM_StochasticMStep(benchmark::State& state) {
  const int length = static_cast<int>(state.range(1));
  const Random25x4 problem(state);
  const irl::MdpView mdp = problem.storage->view();
  const std::vector<double>& reward = problem.reward;
  auto demos = std::make_unique<irl::FixedTrajectories<10, 1500>>();
  if (!SampleOptimal(mdp, reward, 10, length, 12, *demos)) state.SkipWithError("sampling");
  Buffer b(irl::EStepWorkspace::Bytes(mdp.sizes, length) + irl::DemonstrationStatistics::Bytes(mdp.sizes, length) +
           irl::MaxEntWorkspace::Bytes(mdp.sizes, length) + irl::StochasticMStepWorkspace::Bytes(mdp.sizes) + 4096);
  irl::EStepWorkspace ew;
  irl::DemonstrationStatistics stats;
  irl::MaxEntWorkspace mw;
  irl::StochasticMStepWorkspace sw;
  if (ew.Create(b.arena, mdp.sizes, length) != irl::Status::kOk ||
      stats.Create(b.arena, mdp.sizes, length) != irl::Status::kOk ||
      mw.Create(b.arena, mdp.sizes, length) != irl::Status::kOk || sw.Create(b.arena, mdp.sizes) != irl::Status::kOk) {
    state.SkipWithError("workspace");
    return;
  }
  // Complete data: the E-step's marginals are the empirical step distribution.
  std::vector<double> uniform(mdp.sizes.rows(), 0.25);
  std::vector<double> marginals(mdp.sizes.rows() * static_cast<std::size_t>(length));
  irl::EStepModel model;
  model.policy = uniform;
  irl::EStepOutput out;
  out.stats = &stats;
  out.step_marginals = marginals;
  if (irl::ExpectationByForwardBackward(mdp, *demos, model, ew, out) != irl::Status::kOk) {
    state.SkipWithError("E-step");
    return;
  }
  irl::StochasticMStepOptions m;
  m.iterations = 2000;
  m.policy = state.range(2) == 1 ? irl::SgdPolicy::kStationary : irl::SgdPolicy::kTimeIndexed;
  const std::int64_t variant = state.range(0);
  m.variant = variant <= 1 ? irl::StochasticMStep::kSgd
                           : (variant == 2 ? irl::StochasticMStep::kSgdApprox : irl::StochasticMStep::kSgdEmpirical);
  m.visitation = variant == 0 ? irl::SgdVisitation::kRecursive : irl::SgdVisitation::kCarried;
  irl::OptimizerSummary summary;
  for (auto _ : state) {
    std::vector<double> theta(4, 0.0);
    if (irl::SolveStochasticMStep(mdp, marginals, stats.entries(), length, m, mw, sw, theta, &summary) != irl::Status::kOk) {
      state.SkipWithError("M-step");
      break;
    }
    benchmark::DoNotOptimize(theta.data());
  }
  state.counters["push_forwards"] = static_cast<double>(summary.visitation_steps);
  state.counters["policy_sweeps"] = static_cast<double>(summary.policy_sweeps);
  state.counters["updates_per_second"] =
      benchmark::Counter(static_cast<double>(m.iterations), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StochasticMStep)
    ->ArgNames({"variant", "length", "stationary"})
    ->ArgsProduct({{0, 1, 2, 3}, {10, 50, 100, 150}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
