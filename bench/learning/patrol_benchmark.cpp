// The observer's decision on the patrol task (irl patrol, docs/patrol.md): from the end of the
// observation to a plan, on the small map with two patrollers, 180 s observed at observability
// 0.5, the learner on the host's two-thread pool, 64 projections per forecast. Argument: the
// method (0 known-policy, 1 mirl-star, 2 mirl-star-ne, 3 mirl-star-int, 4 hdem-blocked,
// 5 mhdem-int). Each iteration is one
// attempt with its own seed; the time recorded is the decision's alone (manual time): the
// learning plus one forecast and plan, as the platform clock measured them inside the attempt.
// Counters: learning and one plan in seconds, the decision as a share of the 2-second patrol
// step and of the 20-minute time limit, the share of attempts that reached the goal, mean LBA.
// The goals: a decision under 0.25 s with mIRL*+Int and under 1 s with Blocked-Gibbs Hidden Data
// EM, on two cores.

#include <benchmark/benchmark.h>

#include "irl/host/patrol.hpp"

namespace {

constexpr irl::host::PatrolMethod kMethods[] = {irl::host::PatrolMethod::kKnownPolicy, irl::host::PatrolMethod::kMirlStar,
                                                irl::host::PatrolMethod::kMirlStarNe,
                                                irl::host::PatrolMethod::kMirlStarInt, irl::host::PatrolMethod::kHdemBlocked,
                                                irl::host::PatrolMethod::kMhdemInt};

void BM_PatrolDecision(benchmark::State& state) {
  irl::host::PatrolRunOptions options;
  options.method = kMethods[state.range(0)];
  options.rollouts = 64;
  options.threads = 2;
  double learning = 0.0, plan = 0.0, reached = 0.0, lba = 0.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    options.seed = seed++;
    const irl::host::PatrolRunResult r = irl::host::RunPatrolAttempt(options);
    const irl::PatrolAttemptOutcome& o = r.outcome;
    const double one_plan = o.plans > 0 ? o.planning_seconds / o.plans : 0.0;
    state.SetIterationTime(o.learning_seconds + one_plan);
    learning += o.learning_seconds;
    plan += one_plan;
    reached += o.goal_reached ? 1.0 : 0.0;
    lba += r.MeanLba();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["learning_s"] = learning / n;
  state.counters["plan_s"] = plan / n;
  state.counters["decision_per_step"] = (learning + plan) / n / 2.0;
  state.counters["decision_per_limit"] = (learning + plan) / n / 1200.0;
  state.counters["goal_reached"] = reached / n;
  state.counters["lba"] = lba / n;
}

BENCHMARK(BM_PatrolDecision)->ArgName("method")->DenseRange(0, 5)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
