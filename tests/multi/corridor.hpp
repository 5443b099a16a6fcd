#pragma once
// A corridor two patrollers walk back and forth in, meeting in the middle: a small multi-agent
// problem for the tests (the patrol map of the domains layer is the large one).
//
// Cells 0 .. kCells - 1 in a row, headings east (0) and west (1): state 2 c + h, place c.
// Actions: Forward (to the next cell in the heading, staying put at a wall), Turn (reverse the
// heading in place), Stop. Forward and Turn succeed with kSuccess, else the agent stays.
// Features: 0 moved (a Forward that leaves the cell), 1 + c turned towards the centre in cell c
// (from facing away from the corridor's middle), kCells + 1 the rest (Stop, Forward into a
// wall, a turn away from the centre). The true weights pay 1 per move, 2 for turning back in
// the patrol's end cells 1 and kCells - 2, -2 for turning back anywhere else and -1 for the
// rest: each agent patrols between cells 1 and kCells - 2. Agent 0 starts in cell 1 facing east, agent 1 in the other
// end cell facing west, so they meet in the middle.
//
// The interaction: length 2, completion 0.5, strategies Sidestep [Forward], Turn around
// [Turn, Forward] and Stop [Stop], with the payoffs of the corresponding rows and columns of
// Table 6.1 (five pure equilibria, like the table's).

#include <array>
#include <cstdint>

#include "irl/irl.hpp"
#include "irl/multi/interaction.hpp"

namespace irl::testing {

inline constexpr int kCells = 8;
inline constexpr int kCorridorStates = 2 * kCells;
inline constexpr int kCorridorFeatures = kCells + 2;
inline constexpr double kSuccess = 0.9;
using CorridorMdp = FixedMdp<kCorridorStates, 3, 2, kCorridorFeatures>;

inline std::array<double, kCorridorFeatures> CorridorWeights() {
  std::array<double, kCorridorFeatures> w{};
  for (double& x : w) x = -2.0;
  w[0] = 1.0;
  w[1 + 1] = 2.0;
  w[1 + kCells - 2] = 2.0;
  w[kCells + 1] = -1.0;
  return w;
}

/// Builds agent `agent`'s corridor MDP (its start differs), moves succeeding with `success`;
/// state `terminal` (if not -1) is terminal, every action there counting as "the rest".
/// Returns false on a failure.
inline bool BuildCorridor(int agent, CorridorMdp& m, double success = kSuccess, int terminal = -1) {
  if (m.Reset(MdpSizes{kCorridorStates, 3, 2, kCorridorFeatures}, 0.95) != Status::kOk) return false;
  for (int c = 0; c < kCells; ++c) {
    for (int h = 0; h < 2; ++h) {
      const int s = 2 * c + h;
      if (s == terminal) {
        if (m.SetTerminal(s) != Status::kOk) return false;
        for (int a = 0; a < 3; ++a) {
          if (m.SetFeature(s, a, kCells + 1, 1.0) != Status::kOk) return false;
        }
        continue;
      }
      const int ahead = h == 0 ? c + 1 : c - 1;
      const bool wall = ahead < 0 || ahead >= kCells;
      if (wall) {
        if (m.AddTransition(s, 0, s, 1.0) != Status::kOk) return false;
        if (m.SetFeature(s, 0, kCells + 1, 1.0) != Status::kOk) return false;
      } else {
        if (m.AddTransition(s, 0, 2 * ahead + h, success) != Status::kOk) return false;
        if (success < 1.0 && m.AddTransition(s, 0, s, 1.0 - success) != Status::kOk) return false;
        if (m.SetFeature(s, 0, 0, 1.0) != Status::kOk) return false;
      }
      if (m.AddTransition(s, 1, 2 * c + (1 - h), success) != Status::kOk) return false;
      if (success < 1.0 && m.AddTransition(s, 1, s, 1.0 - success) != Status::kOk) return false;
      const bool away = (c < kCells / 2) == (h == 1);  // west of the middle facing west, or east facing east
      if (m.SetFeature(s, 1, away ? 1 + c : kCells + 1, 1.0) != Status::kOk) return false;
      if (m.AddTransition(s, 2, s, 1.0) != Status::kOk) return false;
      if (m.SetFeature(s, 2, kCells + 1, 1.0) != Status::kOk) return false;
    }
  }
  std::array<double, kCorridorStates> initial{};
  initial[agent == 0 ? 2 * 1 + 0 : 2 * (kCells - 2) + 1] = 1.0;
  return m.SetInitial(initial) == Status::kOk && ValidateMdp(m.view()) == Status::kOk;
}

/// The interaction model's data, owned.
struct CorridorInteraction {
  std::array<std::int32_t, kCorridorStates> place{};
  std::array<std::int32_t, 4> offsets{0, 1, 3, 4};
  std::array<std::int32_t, 4> actions{0, 1, 0, 2};  // Sidestep: F; Turn around: T, F; Stop: S
  // Rows and columns Sidestep, Turn around, Stop of Table 6.1.
  std::array<double, 18> payoffs{5, 5, 5, 5, 5, 5,   //
                                 5, 5, 2, 2, 2, 0,   //
                                 5, 5, 0, 2, 0, 0};
  CorridorInteraction() {
    for (int s = 0; s < kCorridorStates; ++s) place[static_cast<std::size_t>(s)] = s / 2;
  }
  [[nodiscard]] InteractionModel model(int agents = 2) const {
    InteractionModel m;
    m.agents = agents;
    m.place = place;
    m.length = 2;
    m.completion = 0.5;
    m.strategy_offsets = offsets;
    m.strategy_actions = actions;
    m.game = InteractionGame{3, payoffs};
    return m;
  }
};

inline constexpr std::int32_t kSidestep = 0;
inline constexpr std::int32_t kTurnAround = 1;
inline constexpr std::int32_t kStop = 2;

}  // namespace irl::testing
