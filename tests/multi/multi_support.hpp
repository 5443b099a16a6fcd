#pragma once
// Shared helpers for the multi-agent tests: the corridor problem's MDPs, policies and samplers,
// and joint demonstrations drawn from it.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "corridor.hpp"
#include "irl/irl.hpp"
#include "irl/multi/interaction.hpp"
#include "irl/multi/mirl_star.hpp"
#include "test_support.hpp"

namespace irl::testing {

using JointSet = FixedTrajectories<512, 40000>;

/// Two (or more) corridor agents with their optimal policies under the true weights, prepared
/// for sampling.
struct CorridorWorld {
  int agents = 2;
  std::vector<std::unique_ptr<CorridorMdp>> storage;
  std::vector<MdpView> mdps;
  std::vector<std::vector<std::int32_t>> policy;
  std::vector<std::vector<double>> stochastic;
  CorridorInteraction interaction;
  ArenaBuffer buffer{1 << 20};
  std::vector<SamplingWorkspace> samplers;
  bool ok = true;

  explicit CorridorWorld(int n = 2, double success = kSuccess, int terminal = -1) : agents(n) {
    const auto w = CorridorWeights();
    for (int i = 0; i < n; ++i) {
      storage.push_back(std::make_unique<CorridorMdp>());
      ok = ok && BuildCorridor(i % 2, *storage.back(), success, terminal);
      mdps.push_back(storage.back()->view());
    }
    samplers.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n && ok; ++i) {
      const MdpView& m = mdps[static_cast<std::size_t>(i)];
      std::vector<double> reward(m.sizes.rows()), values(kCorridorStates);
      std::vector<std::int32_t> pi(kCorridorStates);
      ValueIterationWorkspace vi;
      ok = ok && vi.Create(buffer.arena, kCorridorStates) == Status::kOk;
      ValueIterationOptions options;
      options.tolerance = 1e-10;
      ok = ok && ComputeReward(m, w, reward) == Status::kOk &&
           SolveValueIteration(m, reward, options, vi, values, pi, nullptr) == Status::kOk;
      std::vector<double> st(m.sizes.rows());
      ok = ok && DeterministicToStochastic(m, pi, st) == Status::kOk;
      ok = ok && samplers[static_cast<std::size_t>(i)].Create(buffer.arena, m.sizes) == Status::kOk &&
           PrepareSampling(m, st, {}, samplers[static_cast<std::size_t>(i)]) == Status::kOk;
      policy.push_back(pi);
      stochastic.push_back(st);
    }
  }
  [[nodiscard]] InteractionModel model() const { return interaction.model(agents); }
  [[nodiscard]] JointAgents joint(std::span<const std::int32_t> profile) const { return {mdps, samplers, profile}; }
};

/// `count` joint trajectories of `length` steps drawn with `profile`; states whose cell is in
/// `hidden_cells` are hidden, with their actions.
inline Status SampleCorridor(const CorridorWorld& world, std::span<const std::int32_t> profile, int count, int length,
                             std::uint64_t seed, std::span<const int> hidden_cells, JointSet& set) {
  set.Clear();
  Rng rng(seed);
  std::vector<Step> scratch(static_cast<std::size_t>(world.agents * length));
  IRL_RETURN_IF_ERROR(
      SampleJointTrajectories(world.model(), world.joint(profile), count, length, rng, scratch, set));
  std::vector<std::uint8_t> hidden(kCorridorStates, 0);
  for (const int c : hidden_cells) {
    hidden[static_cast<std::size_t>(2 * c)] = 1;
    hidden[static_cast<std::size_t>(2 * c + 1)] = 1;
  }
  return OccludeStates(hidden, set);
}

}  // namespace irl::testing
