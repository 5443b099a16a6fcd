#pragma once
/// \file
/// Seeded random MDPs of the kind the dissertation evaluates on (sections 2.6 and 7.4: "random
/// transition and reward functions"): every action applicable in every state, each
/// state-action leading to between min_successors and max_successors distinct states with
/// random probabilities, binary features set with a given density, and true weights uniform
/// in [-1, 1].

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

struct RandomMdpOptions {
  std::int32_t states = 6;
  std::int32_t actions = 4;
  std::int32_t min_successors = 1;
  std::int32_t max_successors = 3;
  std::int32_t features = 4;
  double feature_density = 0.5;  ///< chance that phi_f(s, a) = 1
  double discount = 0.9;

  [[nodiscard]] Status Validate() const {
    const bool ok = states >= 1 && actions >= 1 && min_successors >= 1 &&
                    max_successors >= min_successors && max_successors <= states &&
                    max_successors <= 255 && features >= 0 && feature_density >= 0.0 &&
                    feature_density <= 1.0 && discount >= 0.0 && discount < 1.0;
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
  [[nodiscard]] MdpSizes sizes() const { return MdpSizes{states, actions, max_successors, features}; }
};

/// Fills `mdp` with a random MDP drawn from `rng` and `weights` (F entries) with true weights.
/// The initial distribution is uniform. Fails with kInvalidOptions, kCapacityExceeded (storage),
/// or kInvalidArgument (weights size). O(S A K^2 + S A F).
[[nodiscard]] inline Status GenerateRandomMdp(const RandomMdpOptions& options, Rng& rng,
                                              MdpStorage& mdp, std::span<double> weights) {
  IRL_RETURN_IF_ERROR(options.Validate());
  if (weights.size() != static_cast<std::size_t>(options.features)) return Status::kInvalidArgument;
  IRL_RETURN_IF_ERROR(mdp.Reset(options.sizes(), options.discount));
  const auto span_width = static_cast<std::uint32_t>(options.max_successors - options.min_successors + 1);
  for (std::int32_t s = 0; s < options.states; ++s) {
    for (std::int32_t a = 0; a < options.actions; ++a) {
      const auto count =
          options.min_successors + static_cast<std::int32_t>(rng.UniformBelow(span_width));
      std::int32_t chosen[255];
      double raw[255];
      double total = 0.0;
      for (std::int32_t k = 0; k < count; ++k) {
        bool fresh = false;
        while (!fresh) {  // distinct successors; count <= states, so this ends
          chosen[k] = static_cast<std::int32_t>(rng.UniformBelow(static_cast<std::uint32_t>(options.states)));
          fresh = true;
          for (std::int32_t j = 0; j < k; ++j) fresh = fresh && chosen[j] != chosen[k];
        }
        raw[k] = 0.05 + rng.NextDouble();  // bounded away from 0 so every successor is reachable
        total += raw[k];
      }
      for (std::int32_t k = 0; k < count; ++k) {
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, chosen[k], raw[k] / total));
      }
      for (std::int32_t f = 0; f < options.features; ++f) {
        if (rng.NextDouble() < options.feature_density) IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, f, 1.0));
      }
    }
  }
  for (double& w : weights) w = 2.0 * rng.NextDouble() - 1.0;
  return Status::kOk;
}

}  // namespace irl
