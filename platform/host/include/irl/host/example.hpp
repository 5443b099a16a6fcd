#pragma once
/// \file
/// The built-in example of `irl example`: a 5 x 5 gridworld with a goal, a strip of hazard
/// cells and slippery moves, small enough to read and large enough to show occlusion.
///
/// Cells are numbered s = 5 row + column, row 0 at the top. Actions: 0 north, 1 east, 2 south,
/// 3 west. A move goes the intended way with probability 0.8 and to either side with 0.1 each;
/// a move off the grid leaves the agent where it is. The goal, cell 4 (top right), is absorbing.
/// Cells 7, 12 and 17 (the middle of column 2) are hazards. Features: 0 "at the goal" (1 in
/// the goal), 1 "in a hazard" (1 in a hazard cell), 2 "a step taken" (1 everywhere but the goal).
/// True weights (1, -1, -0.1), discount 0.9, start uniform over the bottom row (cells 20-24).

#include <memory>
#include <string>
#include <vector>

#include "irl/host/host_mdp.hpp"

namespace irl::host {

/// Grid side of the example.
inline constexpr int kExampleGridSide = 5;
/// The goal cell of the example.
inline constexpr int kExampleGoal = 4;

/// Builds the example gridworld and writes its true weights into `weights` (3 entries, if not
/// null). The result passes irl::ValidateMdp; nullptr would mean the core refused a transition
/// or feature of this fixed model, which its tests rule out.
[[nodiscard]] std::unique_ptr<HostMdp> MakeExampleGridworld(std::vector<double>* weights);

/// The example's transition features as an irl-transition-features/1 file: a move north or
/// south relies on "north_south", one east or west on "east_west", and its intended outcome is
/// the cell it moves to; the goal's self-loops use no feature. Positions put row 0 at the top,
/// one metre apart.
[[nodiscard]] std::string ExampleTransitionFeaturesJson();

}  // namespace irl::host
