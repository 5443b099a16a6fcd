#pragma once
// Helpers for the learners' tests: an expert's demonstrations on a seeded random MDP.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
#include "irl/learning/demonstrations.hpp"
#include "test_support.hpp"

namespace irl::testing {

using Demonstrations = FixedTrajectories<512, 20000>;

/// Samples `count` trajectories of `length` from the optimal (hard) policy of `p`.
inline std::unique_ptr<Demonstrations> SampleExpert(const RandomProblem& p, int count, int length,
                                                    std::uint64_t seed, std::vector<std::int32_t>* policy_out = nullptr) {
  const MdpView mdp = p.mdp();
  auto set = std::make_unique<Demonstrations>();
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(mdp.num_states()) + SamplingWorkspace::Bytes(mdp.sizes) + 256);
  ValueIterationWorkspace vw;
  SamplingWorkspace sw;
  if (vw.Create(buffer.arena, mdp.num_states()) != Status::kOk) return set;
  if (sw.Create(buffer.arena, mdp.sizes) != Status::kOk) return set;
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states())), stochastic(mdp.sizes.rows());
  std::vector<std::int32_t> pi(static_cast<std::size_t>(mdp.num_states()));
  if (SolveValueIteration(mdp, p.reward, {}, vw, v, pi, nullptr) != Status::kOk) return set;
  if (DeterministicToStochastic(mdp, pi, stochastic) != Status::kOk) return set;
  if (PrepareSampling(mdp, stochastic, {}, sw) != Status::kOk) return set;
  Rng rng(seed);
  if (SampleTrajectories(mdp, sw, count, length, rng, *set) != Status::kOk) set->Clear();
  if (policy_out != nullptr) *policy_out = pi;
  return set;
}

/// The time-indexed soft policy of `weights` over `horizon` steps (finite-horizon soft value
/// iteration, undiscounted); empty on failure.
inline std::vector<double> SoftPolicy(const MdpView& mdp, const std::vector<double>& weights, int horizon) {
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
  SoftValueIterationWorkspace w;
  std::vector<double> reward(mdp.sizes.rows()), v(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> pi(mdp.sizes.rows() * static_cast<std::size_t>(horizon));
  if (w.Create(buffer.arena, mdp.num_states(), mdp.num_actions()) != Status::kOk) return {};
  if (ComputeReward(mdp, weights, reward) != Status::kOk) return {};
  if (SolveFiniteHorizonSoftValueIteration(mdp, reward, horizon, 1.0, w, v, pi) != Status::kOk) return {};
  return pi;
}

/// A side x side gridworld whose episodes end at the goal: cells s = side * row + column, row 0
/// at the top; actions north, east, south, west succeed with probability 0.8 and slip to either
/// side with 0.1 each (a move off the grid stays). The goal (top right) is terminal; the cells of
/// column side / 2 in rows 1 .. side - 2 are hazards. Features: 0 at the goal, 1 in a hazard,
/// 2 a step taken (1 everywhere but the goal). True weights (10, -5, -2), so that even the soft
/// expert, whose entropy is worth up to log 4 a step, heads for the goal; start uniform over the
/// bottom row.
using GoalGridMdp = FixedMdp<49, 4, 3, 3>;
struct GoalGrid {
  std::unique_ptr<GoalGridMdp> storage = std::make_unique<GoalGridMdp>();
  std::vector<double> weights = {10.0, -5.0, -2.0};
  std::vector<double> reward;
  int side = 0;

  [[nodiscard]] MdpView mdp() const { return storage->view(); }
  [[nodiscard]] std::int32_t goal() const { return side - 1; }
};

inline GoalGrid MakeGoalGrid(int side, double discount) {
  GoalGrid g;
  g.side = side;
  GoalGridMdp& m = *g.storage;
  if (m.Reset(MdpSizes{side * side, 4, 3, 3}, discount) != Status::kOk) return g;
  const int dr[4] = {-1, 0, 1, 0};
  const int dc[4] = {0, 1, 0, -1};
  auto move = [&](int r, int c, int d) {
    const int nr = r + dr[d], nc = c + dc[d];
    return (nr < 0 || nr >= side || nc < 0 || nc >= side) ? r * side + c : nr * side + nc;
  };
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const std::int32_t s = r * side + c;
      const bool hazard = c == side / 2 && r >= 1 && r <= side - 2;
      for (std::int32_t a = 0; a < 4; ++a) {
        if (s == g.goal()) {
          if (m.SetFeature(s, a, 0, 1.0) != Status::kOk) return g;
          continue;
        }
        if (m.AddTransition(s, a, move(r, c, a), 0.8) != Status::kOk ||
            m.AddTransition(s, a, move(r, c, (a + 1) % 4), 0.1) != Status::kOk ||
            m.AddTransition(s, a, move(r, c, (a + 3) % 4), 0.1) != Status::kOk ||
            m.SetFeature(s, a, 2, 1.0) != Status::kOk || (hazard && m.SetFeature(s, a, 1, 1.0) != Status::kOk)) {
          return g;
        }
      }
    }
  }
  if (m.SetTerminal(g.goal()) != Status::kOk) return g;
  std::vector<double> initial(static_cast<std::size_t>(side * side), 0.0);
  for (int c = 0; c < side; ++c) initial[static_cast<std::size_t>((side - 1) * side + c)] = 1.0 / side;
  if (m.SetInitial(initial) != Status::kOk) return g;
  g.reward.resize(g.mdp().sizes.rows());
  if (ComputeReward(g.mdp(), g.weights, g.reward) != Status::kOk) g.reward.clear();
  return g;
}

/// Samples `count` episodes of at most `max_length` steps from the soft (maximum-entropy)
/// expert of `reward`: pi(a | s) proportional to exp Q_soft(s, a), discounted soft value
/// iteration. Episodes end at terminal states, so their lengths differ.
inline std::unique_ptr<Demonstrations> SampleSoftExpert(const MdpView& mdp, std::span<const double> reward, int count,
                                                        int max_length, std::uint64_t seed) {
  auto set = std::make_unique<Demonstrations>();
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()) +
                     SamplingWorkspace::Bytes(mdp.sizes));
  SoftValueIterationWorkspace vw;
  SamplingWorkspace sw;
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states())), pi(mdp.sizes.rows());
  if (vw.Create(buffer.arena, mdp.num_states(), mdp.num_actions()) != Status::kOk ||
      sw.Create(buffer.arena, mdp.sizes) != Status::kOk ||
      SolveSoftValueIteration(mdp, reward, {}, vw, v, pi, nullptr) != Status::kOk ||
      PrepareSampling(mdp, pi, {}, sw) != Status::kOk) {
    return set;
  }
  Rng rng(seed);
  if (SampleTrajectories(mdp, sw, count, max_length, rng, *set) != Status::kOk) set->Clear();
  return set;
}

}  // namespace irl::testing
