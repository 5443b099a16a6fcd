#pragma once
// Shared helpers for the core's tests: seeded random problems with their workspaces.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace irl::testing {

using TestMdp = FixedMdp<64, 4, 5, 8>;

/// A random MDP with its true weights and reward, drawn from a seed.
struct RandomProblem {
  std::unique_ptr<TestMdp> storage = std::make_unique<TestMdp>();
  std::vector<double> weights;
  std::vector<double> reward;

  [[nodiscard]] MdpView mdp() const { return storage->view(); }
};

inline RandomProblem MakeRandomProblem(std::uint64_t seed, RandomMdpOptions options = {}) {
  RandomProblem p;
  Rng rng(seed);
  p.weights.resize(static_cast<std::size_t>(options.features));
  if (GenerateRandomMdp(options, rng, *p.storage, p.weights) != Status::kOk) return p;
  p.reward.resize(p.mdp().sizes.rows());
  if (ComputeReward(p.mdp(), p.weights, p.reward) != Status::kOk) p.reward.clear();
  return p;
}

/// Heap memory for an Arena, sized once.
struct ArenaBuffer {
  explicit ArenaBuffer(std::size_t bytes) : memory(bytes + 64), arena(memory.data(), memory.size()) {}
  std::vector<std::byte> memory;
  Arena arena;
};

}  // namespace irl::testing
