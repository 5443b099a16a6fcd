// mIRL*+Int on the 124-state patrol map (sections 7.1.5, 7.1.6): two to four patrollers play the
// hallway game of Table 6.1, one 180-step joint trajectory each, the observer seeing the 15
// cells nearest the centre (observability 0.48); Nelder-Mead limited to 125 iterations from zero
// weights, 16 joint rollouts per projection. Arguments: agents, threads of the learner's pool.
// The time is that of the solve alone (manual time); setup and scoring are outside it.
// Counters: equilibria, iterations, objective evaluations, evaluations per second, mean LBA.
// BM_JointGibbsSweepPatrol: the multi-agent Gibbs E-step's sweeps on the same map.
// The goals: under 0.2 s for two agents with both cores, under 2 s for four (the
// dissertation: 156 s and about 1,350 s).

#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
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

/// One 180-step joint trajectory of two patrollers playing (Sidestep, Stop), the 15 cells
/// nearest the centre seen, and the true soft policies: the multi-agent E-step's problem.
struct JointPatrol {
  std::unique_ptr<irl::PatrolMdp> storage = std::make_unique<irl::PatrolMdp>();
  std::vector<irl::MdpView> mdps;
  std::vector<std::vector<double>> policies;
  irl::PatrolInteraction game;
  std::unique_ptr<irl::FixedTrajectories<8, 4000>> demos = std::make_unique<irl::FixedTrajectories<8, 4000>>();
  std::vector<std::uint8_t> candidates;
  bool ok = false;

  JointPatrol() {
    const irl::PatrolOptions options;
    if (irl::BuildPatrolMdp(options, *storage) != irl::Status::kOk) return;
    const irl::MdpView mdp = storage->view();
    mdps.assign(2, mdp);
    std::vector<double> reward(mdp.sizes.rows()), values(irl::kPatrolStates), policy(mdp.sizes.rows());
    std::vector<std::byte> memory(irl::SoftValueIterationWorkspace::Bytes(irl::kPatrolStates, irl::kPatrolActions) +
                                  2 * irl::SamplingWorkspace::Bytes(mdp.sizes) + 1024);
    irl::Arena arena(memory.data(), memory.size());
    irl::SoftValueIterationWorkspace soft;
    if (soft.Create(arena, irl::kPatrolStates, irl::kPatrolActions) != irl::Status::kOk ||
        irl::ComputeReward(mdp, options.true_weights, reward) != irl::Status::kOk ||
        irl::SolveSoftValueIteration(mdp, reward, {}, soft, values, policy, nullptr) != irl::Status::kOk) {
      return;
    }
    policies.assign(2, policy);
    std::array<irl::SamplingWorkspace, 2> samplers;
    for (irl::SamplingWorkspace& sw : samplers) {
      if (sw.Create(arena, mdp.sizes) != irl::Status::kOk || irl::PrepareSampling(mdp, policy, {}, sw) != irl::Status::kOk) return;
    }
    const std::array<std::int32_t, 2> profile{irl::PatrolInteraction::kSidestep, irl::PatrolInteraction::kStop};
    irl::Rng rng(5);
    std::vector<irl::Step> scratch(2 * 180);
    if (irl::SampleJointTrajectories(game.model(), irl::JointAgents{mdps, samplers, profile}, 1, 180, rng, scratch,
                                     *demos) != irl::Status::kOk) {
      return;
    }
    std::vector<std::uint8_t> hidden(irl::kPatrolStates, 1);
    for (std::int32_t c = 8; c <= 22; ++c) {
      for (std::int32_t h = 0; h < irl::kPatrolHeadings; ++h) hidden[static_cast<std::size_t>(4 * c + h)] = 0;
    }
    candidates.resize(2 * hidden.size());
    for (std::size_t k = 0; k < candidates.size(); ++k) candidates[k] = hidden[k % hidden.size()];
    ok = irl::OccludeStates(hidden, *demos) == irl::Status::kOk;
  }
};

/// The multi-agent E-step on JointPatrol: one chain of `samples` kept sweeps (no burn-in) by
/// the sampler of the argument (JointSampler: 0 Gibbs, 1 Blocked, 2 Multi-Agent Blocked).
/// Counters: seconds per sweep, blocks drawn per second, hidden agent-steps.
void BM_JointGibbsSweepPatrol(benchmark::State& state) {
  const JointPatrol p;
  if (!p.ok) {
    state.SkipWithError("setup");
    return;
  }
  const irl::MdpSizes z = p.mdps[0].sizes;
  const std::array<irl::MdpSizes, 2> sizes{z, z};
  irl::MultiHiddenDataEmCapacity c;
  c.agents = 2;
  c.joint_trajectories = 1;
  c.horizon = 180;
  c.block_candidates = 256 * 256;  // both agents hidden: (64 candidate states x 4 actions)^2
  std::vector<std::byte> memory(irl::MultiHiddenDataEmWorkspace::Bytes(sizes, c) + 4096);
  irl::Arena arena(memory.data(), memory.size());
  auto w = std::make_unique<irl::MultiHiddenDataEmWorkspace>();
  if (w->Create(arena, sizes, c) != irl::Status::kOk) {
    state.SkipWithError("workspace");
    return;
  }
  irl::MultiHiddenDataEmOptions options;
  const std::array<std::int32_t, 2> profile{irl::PatrolInteraction::kSidestep, irl::PatrolInteraction::kStop};
  options.equilibrium = profile;
  options.hidden_candidates = p.candidates;
  options.gibbs.sampler = static_cast<irl::JointSampler>(state.range(0));
  options.gibbs.burn_in = 0;
  options.gibbs.samples = state.range(0) == 2 ? 1 : 5;
  options.gibbs.chains = 1;
  const std::array<std::span<const double>, 2> pi{p.policies[0], p.policies[1]};
  const irl::InteractionModel model = p.game.model();
  std::int64_t draws = 0;
  for (auto _ : state) {
    irl::MultiHiddenDataEmSummary summary;
    if (irl::detail::JointExpectation(model, p.mdps, *p.demos, pi, options, options.m_step, 0, *w, summary) !=
        irl::Status::kOk) {
      state.SkipWithError("E-step");
      return;
    }
    draws += summary.draws;
  }
  int hidden = 0;
  for (std::int32_t k = 0; k < p.demos->size(); ++k) {
    for (const irl::Step& x : p.demos->Trajectory(k)) hidden += x.state_observed() ? 0 : 1;
  }
  const double sweeps = static_cast<double>(state.iterations()) * options.gibbs.samples;
  state.counters["hidden_agent_steps"] = hidden;
  state.counters["sweeps_per_second"] = benchmark::Counter(sweeps, benchmark::Counter::kIsRate);
  state.counters["blocks_per_second"] = benchmark::Counter(static_cast<double>(draws), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_JointGibbsSweepPatrol)->ArgName("sampler")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
