#pragma once
// Shared helpers of the stress and deadline tests: seeded problems at the edges of the numerical
// range, demonstrations with every state hidden, a fake clock, and finiteness checks.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
#include "irl/learning/demonstrations.hpp"
#include "learning_support.hpp"
#include "test_support.hpp"

namespace irl::stress {

using testing::ArenaBuffer;
using testing::Demonstrations;
using testing::RandomProblem;

inline constexpr double kHugeWeight = 1e6;     ///< largest |weight|, so |R(s, a)| up to 4e6
inline constexpr double kSlowDiscount = 0.999;  ///< 1 / (1 - discount) = 1000
inline constexpr double kTiny = 1e-12;          ///< the unlikely outcome of a near-deterministic row

enum class Transitions : std::uint8_t {
  kRandom,             ///< GenerateRandomMdp: 1 to 5 successors, the other slots padding
  kNearDeterministic,  ///< each row: one successor with 1 - 1e-12, another with 1e-12
  kNearUniform,        ///< each row: 5 successors with 0.2 +- 1e-13
};

struct StressSpec {
  Transitions transitions = Transitions::kRandom;
  std::int32_t states = 12;
  double weight_scale = kHugeWeight;
  double discount = kSlowDiscount;
  /// Makes the last action inapplicable in every third state (a row of padding slots only).
  bool drop_actions = true;
};

/// A seeded MDP with 4 actions, 5 successor slots and 4 binary features; weights uniform in
/// [-weight_scale, weight_scale] and the reward they give.
inline RandomProblem MakeStressProblem(std::uint64_t seed, const StressSpec& spec) {
  RandomProblem p;
  Rng rng(seed);
  constexpr std::int32_t kActions = 4;
  constexpr std::int32_t kSlots = 5;
  constexpr std::int32_t kFeatures = 4;
  const std::int32_t n = spec.states;
  p.weights.assign(kFeatures, 0.0);
  if (spec.transitions == Transitions::kRandom) {
    RandomMdpOptions options;
    options.states = n;
    options.actions = kActions;
    options.min_successors = 1;
    options.max_successors = kSlots;
    options.features = kFeatures;
    options.discount = spec.discount;
    if (GenerateRandomMdp(options, rng, *p.storage, p.weights) != Status::kOk) return p;
    for (double& w : p.weights) w *= spec.weight_scale;
  } else {
    if (p.storage->Reset(MdpSizes{n, kActions, kSlots, kFeatures}, spec.discount) != Status::kOk) return p;
    for (std::int32_t s = 0; s < n; ++s) {
      for (std::int32_t a = 0; a < kActions; ++a) {
        if (spec.drop_actions && a == kActions - 1 && s % 3 == 0) continue;
        if (spec.transitions == Transitions::kNearDeterministic) {
          const std::int32_t main = (s + a + 1) % n;
          std::int32_t other = (s + 2 * a + 3) % n;
          if (other == main) other = (main + 1) % n;
          if (p.storage->AddTransition(s, a, main, 1.0 - kTiny) != Status::kOk) return p;
          if (p.storage->AddTransition(s, a, other, kTiny) != Status::kOk) return p;
        } else {
          for (std::int32_t k = 0; k < kSlots; ++k) {
            const double jitter = 1e-13 * static_cast<double>(k - 2);
            if (p.storage->AddTransition(s, a, (s + k * (a + 1)) % n, 0.2 + jitter) != Status::kOk) return p;
          }
        }
        for (std::int32_t f = 0; f < kFeatures; ++f) {
          if (rng.NextDouble() < 0.5 && p.storage->SetFeature(s, a, f, 1.0) != Status::kOk) return p;
        }
      }
    }
    for (double& w : p.weights) w = spec.weight_scale * (2.0 * rng.NextDouble() - 1.0);
  }
  p.reward.resize(p.mdp().sizes.rows());
  if (ComputeReward(p.mdp(), p.weights, p.reward) != Status::kOk) p.reward.clear();
  return p;
}

/// The uniform policy over each state's applicable actions (S * A).
inline std::vector<double> UniformPolicy(const MdpView& mdp) {
  std::vector<double> pi(mdp.sizes.rows(), 0.0);
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    int applicable = 0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) applicable += mdp.IsApplicable(s, a) ? 1 : 0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (mdp.IsApplicable(s, a)) pi[mdp.Row(s, a)] = 1.0 / applicable;
    }
  }
  return pi;
}

/// `count` trajectories of `length` steps sampled from the uniform policy (seeded).
inline std::unique_ptr<Demonstrations> SampleUniform(const MdpView& mdp, int count, int length, std::uint64_t seed) {
  auto set = std::make_unique<Demonstrations>();
  ArenaBuffer buffer(SamplingWorkspace::Bytes(mdp.sizes));
  SamplingWorkspace w;
  const std::vector<double> pi = UniformPolicy(mdp);
  Rng rng(seed);
  if (w.Create(buffer.arena, mdp.sizes) != Status::kOk || PrepareSampling(mdp, pi, {}, w) != Status::kOk ||
      SampleTrajectories(mdp, w, count, length, rng, *set) != Status::kOk) {
    set->Clear();
  }
  return set;
}

/// Hides the state and the action of every step.
inline void HideEverything(Demonstrations& set) {
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (Step& x : set.MutableTrajectory(i)) x = Step{};
  }
}

/// Hides every `period`-th step (state and action), starting at step `first`.
inline void HideEvery(Demonstrations& set, int period, int first) {
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<Step> steps = set.MutableTrajectory(i);
    for (std::size_t t = static_cast<std::size_t>(first); t < steps.size(); t += static_cast<std::size_t>(period)) {
      steps[t] = Step{};
    }
  }
}

/// Index of the first entry that is NaN or infinite, or -1.
inline long FirstNonFinite(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) return static_cast<long>(i);
  }
  return -1;
}

/// A fake monotonic clock: each reading returns a time one nanosecond later than the last, and
/// the readings are counted. `After(k)` sets a deadline that the k-th reading after it finds
/// passed (readings 1 .. k-1 find it open), so a solve stops at a known point without any real
/// time being involved.
struct TickClock {
  std::uint64_t now = 1000;
  int reads = 0;          ///< readings since the last After()
  int open_readings = 0;  ///< readings that find the last deadline open

  [[nodiscard]] Deadline After(int readings) {
    const Deadline d = Deadline::After(Clock{&Read, this}, static_cast<std::uint64_t>(readings));
    reads = 0;
    open_readings = readings - 1;
    return d;
  }
  /// Readings that found the deadline passed.
  [[nodiscard]] int ExpiredReadings() const { return reads > open_readings ? reads - open_readings : 0; }

 private:
  static std::uint64_t Read(const void* context) {
    auto* self = const_cast<TickClock*>(static_cast<const TickClock*>(context));
    ++self->reads;
    return self->now++;
  }
};

}  // namespace irl::stress
