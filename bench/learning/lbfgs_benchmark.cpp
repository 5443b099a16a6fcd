// The full MaxEnt IRL solve on a 25 x 4 random MDP from 10 trajectories of length 10 (the
// setup of BM_MaxEntSolveRandom25x4 in learning_benchmark.cpp), by the host layer's L-BFGS on
// Ceres beside the core's adaptive exponentiated gradient. The first argument picks the expert:
// 0 the optimal (deterministic) policy, as in learning_benchmark.cpp, whose dual only approaches
// its infimum as the weights grow; 1 the soft policy of the true weights, whose dual has a finite
// minimiser. The second picks the tolerance on the max-norm of the scaled gradient: 0 each
// solver's default (AEG 1e-4, L-BFGS 1e-6), 1 both at 1e-8. Counters: the dual evaluations and
// iterations of one solve, the scaled dual and gradient max-norm it ends at, and solves and dual
// evaluations per second.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "irl/host/lbfgs_m_step.hpp"
#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace {

constexpr int kTrajectories = 10;
constexpr int kLength = 10;

struct Buffer {
  explicit Buffer(std::size_t bytes) : memory(bytes), arena(memory.data(), memory.size()) {}
  std::vector<std::byte> memory;
  irl::Arena arena;
};

/// The 25 x 4 random MDP of BM_MaxEntSolveRandom25x4 with the expert's demonstrations and
/// their statistics.
struct Problem {
  std::unique_ptr<irl::FixedMdp<25, 4, 3, 4>> storage = std::make_unique<irl::FixedMdp<25, 4, 3, 4>>();
  irl::FixedTrajectories<kTrajectories, kTrajectories * kLength> demos;
  Buffer buffer{1 << 20};
  irl::DemonstrationStatistics stats;
  irl::MaxEntWorkspace workspace;

  [[nodiscard]] irl::MdpView mdp() const { return storage->view(); }
};

/// Builds the problem; false (with the reason in `error`) if a step fails.
bool MakeProblem(bool soft_expert, Problem& p, const char** error) {
  irl::RandomMdpOptions options;
  options.states = 25;
  std::vector<double> weights(4);
  irl::Rng rng(11);
  *error = "mdp";
  if (irl::GenerateRandomMdp(options, rng, *p.storage, weights) != irl::Status::kOk) return false;
  const irl::MdpView mdp = p.mdp();
  std::vector<double> reward(mdp.sizes.rows());
  *error = "reward";
  if (irl::ComputeReward(mdp, weights, reward) != irl::Status::kOk) return false;
  Buffer b(1 << 20);
  irl::SamplingWorkspace sw;
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> pi(mdp.sizes.rows() * static_cast<std::size_t>(kLength));
  *error = "expert policy";
  if (sw.Create(b.arena, mdp.sizes) != irl::Status::kOk) return false;
  if (soft_expert) {
    irl::SoftValueIterationWorkspace soft;
    if (soft.Create(b.arena, mdp.num_states(), mdp.num_actions()) != irl::Status::kOk ||
        irl::SolveFiniteHorizonSoftValueIteration(mdp, reward, kLength, 1.0, soft, v, pi) != irl::Status::kOk) {
      return false;
    }
  } else {
    irl::ValueIterationWorkspace vw;
    std::vector<std::int32_t> policy(static_cast<std::size_t>(mdp.num_states()));
    if (vw.Create(b.arena, mdp.num_states()) != irl::Status::kOk ||
        irl::SolveValueIteration(mdp, reward, {}, vw, v, policy, nullptr) != irl::Status::kOk ||
        irl::DeterministicToStochastic(mdp, policy, std::span<double>(pi).first(mdp.sizes.rows())) !=
            irl::Status::kOk) {
      return false;
    }
  }
  *error = "sampling";
  if (irl::PrepareSampling(mdp, std::span<const double>(pi).first(mdp.sizes.rows()), {}, sw) != irl::Status::kOk) {
    return false;
  }
  irl::Rng sample_rng(12);
  if (irl::SampleTrajectories(mdp, sw, kTrajectories, kLength, sample_rng, p.demos) != irl::Status::kOk) return false;
  *error = "workspace";
  if (p.stats.Create(p.buffer.arena, mdp.sizes, kLength) != irl::Status::kOk ||
      p.workspace.Create(p.buffer.arena, mdp.sizes, kLength) != irl::Status::kOk) {
    return false;
  }
  *error = "statistics";
  return irl::ComputeDemonstrationStatistics(mdp, p.demos, irl::HiddenSteps::kRequireComplete, 1.0, p.stats) ==
         irl::Status::kOk;
}

void Report(benchmark::State& state, int evaluations, int iterations, double dual, double gradient_norm) {
  const auto solves = static_cast<double>(state.iterations());
  state.counters["scaled_dual"] = dual;
  state.counters["gradient_norm"] = gradient_norm;
  state.counters["dual_evaluations"] = evaluations;
  state.counters["solver_iterations"] = iterations;
  state.counters["solves_per_second"] = benchmark::Counter(solves, benchmark::Counter::kIsRate);
  state.counters["evaluations_per_second"] =
      benchmark::Counter(solves * static_cast<double>(evaluations), benchmark::Counter::kIsRate);
}

void BM_MaxEntLbfgsRandom25x4(benchmark::State& state) {
  Problem p;
  const char* error = "";
  if (!MakeProblem(state.range(0) == 1, p, &error)) {
    state.SkipWithError(error);
    return;
  }
  const irl::MdpView mdp = p.mdp();
  irl::host::MaxEntLbfgsOptions options;
  if (state.range(1) == 1) {
    options.gradient_tolerance = 1e-8;
    options.function_tolerance = 0.0;
  }
  irl::host::MaxEntLbfgsSummary summary;
  for (auto _ : state) {
    std::vector<double> theta(4, 0.0);
    const irl::Status s = irl::host::SolveMaxEntLbfgs(mdp, p.stats, options, p.workspace, theta, &summary);
    if (s != irl::Status::kOk) {
      state.SkipWithError("L-BFGS solve");
      break;
    }
    benchmark::DoNotOptimize(theta.data());
  }
  Report(state, summary.evaluations, summary.iterations, summary.best_value, summary.gradient_norm);
}
// Args: expert (0 optimal, 1 soft), tolerance (0 default, 1 tight).
BENCHMARK(BM_MaxEntLbfgsRandom25x4)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMicrosecond);

void BM_MaxEntAegRandom25x4(benchmark::State& state) {
  Problem p;
  const char* error = "";
  if (!MakeProblem(state.range(0) == 1, p, &error)) {
    state.SkipWithError(error);
    return;
  }
  const irl::MdpView mdp = p.mdp();
  irl::MaxEntOptions options;
  if (state.range(1) == 1) {
    options.optimizer.gradient_tolerance = 1e-8;
    options.optimizer.max_iterations = 20000;
    options.optimizer.stall_iterations = 0;
  }
  irl::OptimizerSummary summary;
  for (auto _ : state) {
    std::vector<double> theta(4, 0.0);
    const irl::Status s = irl::SolveMaxEnt(mdp, p.stats, options, p.workspace, theta, &summary);
    if (s != irl::Status::kOk) {
      state.SkipWithError("AEG solve");
      break;
    }
    benchmark::DoNotOptimize(theta.data());
  }
  Report(state, summary.evaluations, summary.iterations, summary.best_value, summary.gradient_norm);
}
BENCHMARK(BM_MaxEntAegRandom25x4)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMicrosecond);

}  // namespace
