// mIRL*+Int on the 124-state patrol map (sections 7.1.5, 7.1.6): two to four patrollers play the
// hallway game of Table 6.1, one 180-step joint trajectory each, the observer seeing the 15
// cells nearest the centre (observability 0.48); Nelder-Mead limited to 125 iterations from zero
// weights, 16 joint rollouts per projection. Arguments: agents, threads of the learner's pool.
// The time is that of the solve alone (manual time); setup and scoring are outside it.
// Counters: equilibria, iterations, objective evaluations, evaluations per second, mean LBA.
// The goals: under 0.2 s for two agents with both cores, under 2 s for four (the
// dissertation: 156 s and about 1,350 s).

#include <benchmark/benchmark.h>

#include "trials.hpp"

namespace {

void BM_MirlStarIntPatrol(benchmark::State& state) {
  irl::experiments::MultiPatrolTrial setup;
  setup.agents = static_cast<int>(state.range(0));
  setup.threads = static_cast<int>(state.range(1));
  setup.observability = 0.48;
  setup.run_plain = false;
  setup.run_known = false;
  double evaluations = 0.0, iterations = 0.0, lba = 0.0, equilibria = 0.0, seconds = 0.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const irl::experiments::MultiPatrolOutcome o = irl::experiments::RunMultiPatrolTrial(setup, seed++);
    if (o.status != irl::Status::kOk || o.weighted.status != irl::Status::kOk) {
      state.SkipWithError("trial failed");
      return;
    }
    state.SetIterationTime(o.weighted.seconds);
    evaluations += o.weighted.evaluations;
    iterations += o.weighted.iterations;
    lba += o.weighted.lba;
    equilibria = o.equilibria;
    seconds += o.weighted.seconds;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["equilibria"] = equilibria;
  state.counters["iterations"] = iterations / n;
  state.counters["evaluations"] = evaluations / n;
  state.counters["evaluations_per_second"] = seconds > 0.0 ? evaluations / seconds : 0.0;
  state.counters["lba"] = lba / n;
}
BENCHMARK(BM_MirlStarIntPatrol)
    ->ArgNames({"agents", "threads"})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({3, 2})
    ->Args({4, 2})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
