// Value iteration, soft value iteration and visitation sweeps over random MDPs with 25, 124,
// 212 and 1,024 states, 4 actions and 2 to 5 successors per state-action.
//
// Each iteration of a benchmark is ONE sweep through the public API (max_iterations = 1,
// warm-started, so nothing is re-initialised). Counters: `transitions_per_second` counts the
// (state, action, successor) terms a sweep touches, `sweeps_per_second` the sweeps.
//
// BM_PatrolValueIteration is one whole solve of the patrol MDP (124 states, the true weights, the
// mIRL* learners' tolerance of 1e-9), by Jacobi (sweep:0) or Gauss-Seidel (sweep:1) sweeps;
// `sweeps` is how many the solve took.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace {

using BenchMdp = irl::FixedMdp<1024, 4, 5, 16>;

struct Problem {
  std::unique_ptr<BenchMdp> mdp = std::make_unique<BenchMdp>();
  std::vector<double> weights;
  std::vector<double> reward;
  std::vector<std::byte> memory;
  irl::Arena arena;
};

std::unique_ptr<Problem> MakeProblem(int states, int successors, benchmark::State& state) {
  auto p = std::make_unique<Problem>();
  irl::RandomMdpOptions options;
  options.states = states;
  options.actions = 4;
  options.min_successors = successors;
  options.max_successors = successors;
  options.features = 16;
  options.discount = 0.95;
  p->weights.resize(16);
  irl::Rng rng(static_cast<std::uint64_t>(states * 10 + successors));
  if (irl::GenerateRandomMdp(options, rng, *p->mdp, p->weights) != irl::Status::kOk) {
    state.SkipWithError("could not generate the MDP");
    return p;
  }
  p->reward.resize(p->mdp->view().sizes.rows());
  if (irl::ComputeReward(p->mdp->view(), p->weights, p->reward) != irl::Status::kOk) {
    state.SkipWithError("could not compute the reward");
  }
  p->memory.resize(1 << 20);
  p->arena = irl::Arena(p->memory.data(), p->memory.size());
  return p;
}

void SetCounters(benchmark::State& state, int states, int successors) {
  const double transitions = static_cast<double>(states) * 4.0 * successors;
  state.counters["transitions_per_second"] =
      benchmark::Counter(transitions * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sweeps_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["states"] = states;
  state.counters["successors"] = successors;
}

void BM_ValueIterationSweep(benchmark::State& state) {
  const int states = static_cast<int>(state.range(0));
  const int successors = static_cast<int>(state.range(1));
  auto p = MakeProblem(states, successors, state);
  irl::ValueIterationWorkspace w;
  if (w.Create(p->arena, states) != irl::Status::kOk) state.SkipWithError("workspace");
  std::vector<double> values(static_cast<std::size_t>(states), 0.0);
  irl::ValueIterationOptions options;
  options.max_iterations = 1;
  options.warm_start = true;
  options.tolerance = 0.0;
  const irl::MdpView mdp = p->mdp->view();
  for (auto _ : state) {
    const irl::Status s = irl::SolveValueIteration(mdp, p->reward, options, w, values, {}, nullptr);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, states, successors);
}

void BM_SoftValueIterationSweep(benchmark::State& state) {
  const int states = static_cast<int>(state.range(0));
  const int successors = static_cast<int>(state.range(1));
  auto p = MakeProblem(states, successors, state);
  irl::SoftValueIterationWorkspace w;
  if (w.Create(p->arena, states, 4) != irl::Status::kOk) state.SkipWithError("workspace");
  std::vector<double> values(static_cast<std::size_t>(states), 0.0);
  irl::SoftValueIterationOptions options;
  options.max_iterations = 1;
  options.warm_start = true;
  options.tolerance = 0.0;
  const irl::MdpView mdp = p->mdp->view();
  for (auto _ : state) {
    const irl::Status s = irl::SolveSoftValueIteration(mdp, p->reward, options, w, values, {}, nullptr);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, states, successors);
}

void BM_VisitationStep(benchmark::State& state) {
  const int states = static_cast<int>(state.range(0));
  const int successors = static_cast<int>(state.range(1));
  auto p = MakeProblem(states, successors, state);
  std::vector<double> policy(static_cast<std::size_t>(states) * 4, 0.25);
  irl::VisitationWorkspace w;
  if (w.Create(p->arena, states) != irl::Status::kOk) state.SkipWithError("workspace");
  std::vector<double> mu(static_cast<std::size_t>(states));
  const irl::MdpView mdp = p->mdp->view();
  constexpr int kHorizon = 2;  // one push-forward step per call
  for (auto _ : state) {
    const irl::Status s = irl::ComputeHorizonVisitation(mdp, policy, kHorizon, {}, w, mu, {});
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(mu.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, states, successors);
}

void BM_PatrolValueIteration(benchmark::State& state) {
  const irl::PatrolOptions patrol;
  auto storage = std::make_unique<irl::PatrolMdp>();
  if (irl::BuildPatrolMdp(patrol, *storage) != irl::Status::kOk) state.SkipWithError("the patrol MDP");
  const irl::MdpView mdp = storage->view();
  std::vector<double> reward(mdp.sizes.rows());
  if (irl::ComputeReward(mdp, patrol.true_weights, reward) != irl::Status::kOk) state.SkipWithError("the reward");
  std::vector<std::byte> memory(irl::ValueIterationWorkspace::Bytes(irl::kPatrolStates));
  irl::Arena arena(memory.data(), memory.size());
  irl::ValueIterationWorkspace w;
  if (w.Create(arena, irl::kPatrolStates) != irl::Status::kOk) state.SkipWithError("workspace");
  std::vector<double> values(static_cast<std::size_t>(irl::kPatrolStates));
  std::vector<std::int32_t> policy(static_cast<std::size_t>(irl::kPatrolStates));
  irl::ValueIterationOptions options;
  options.tolerance = 1e-9;
  options.sweep = state.range(0) == 1 ? irl::ValueIterationSweep::kGaussSeidel : irl::ValueIterationSweep::kJacobi;
  irl::ValueIterationSummary summary;
  for (auto _ : state) {
    const irl::Status s = irl::SolveValueIteration(mdp, reward, options, w, values, policy, &summary);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  state.counters["sweeps"] = summary.iterations;
  state.counters["solves_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (const int states : {25, 124, 212, 1024}) {
    for (const int successors : {2, 3, 4, 5}) b->Args({states, successors});
  }
}

BENCHMARK(BM_ValueIterationSweep)->Apply(Sizes);
BENCHMARK(BM_SoftValueIterationSweep)->Apply(Sizes);
BENCHMARK(BM_VisitationStep)->Apply(Sizes);
BENCHMARK(BM_PatrolValueIteration)->ArgName("sweep")->Arg(0)->Arg(1);

}  // namespace
