#pragma once
/// \file
/// The small patrol map of sections 7.2 and 7.3 (appendix A.1.3, A.1.4): two patrollers walk a
/// hallway back and forth between two turn-around cells while an observer watches part of it.
/// This header holds the map as data, the patroller MDP of 124 states (31 hallway cells x 4
/// headings) with the reward features of A.1.4, and the transition-feature data of chapter 5
/// (section 7.3.1): the intended outcome psi(s, a) of every state-action and the features it uses.
///
/// The map: what the text gives and what is chosen here.
///  - Given (A.1.3, A.1.4): 31 cells, 4 headings ("the 4 cardinal directions"), 124 states.
///  - Given (A.1.3, features of the same 124-state map): the hallway has a "vertical portion" and
///    "horizontal sections" (plural) of at least 8 states each, and the rewarded turn-around lies
///    between the 4th and 6th states of a horizontal section, with weights (-1, +0.5, -1) on the
///    overlapping groups {2..4}, {4..6}, {6..8}, so the best place to turn is the 5th state.
///  - Given (A.1.4): turn-back features by Manhattan distance from "the center state", 14 of
///    them, with +0.5 on the 12th and -1 on the rest.
///  - Given (7.1.2, 7.2.1): the patrollers move between two goal (turn-around) cells; the
///    hallways continue past them (the figures show shaded turn-around cells inside the map).
///  - Chosen: two horizontal sections of 8 cells joined by a vertical hallway of 15 cells, an
///    S shape (8 + 15 + 8 = 31, so two sections of 8 leave exactly 15 cells for the vertical
///    hallway), with the centre state in the middle of the vertical hallway. With it the turn-back feature at distance X is feature X for X = 1..14, the 5th state of a
///    horizontal section is at distance 12, and the +0.5 of A.1.4 (the 12th turn-back feature)
///    and the best turn of A.1.3 (the 5th horizontal state) fall on the same two cells. The
///    figures are not in the text, so whether the sections point the same way (a U) or opposite
///    ways (this S) is not known; the S is chosen because a half-turn about the centre maps it
///    onto itself, so both patrol ends are alike.
///  - Chosen: the cell size, 1 m (`PatrolOptions::cell_size`); section 7.3.2's Nearby States
///    radius of 1 m then takes in a cell and its hallway neighbours.
///
/// Cells in cell units, x to the east and y to the north, the centre cell at (0, 0). Cell
/// indices run along the hallway, so cell i and cell i + 1 are neighbours and no other pair is:
///
///     y
///     8   0  1  2 [3] 4  5  6  7          cells 0..7: the north section, running west from
///     7                        8                      its corner (cell 7)
///     6                        9
///     .                        .          cells 8..22: the vertical hallway
///     0                       15 (centre)
///     .                        .
///    -7                       22
///    -8                       23 24 25 26[27]28 29 30   cells 23..30: the south section
///        -7 -6 -5 -4 -3 -2 -1  0  1  2  3  4  5  6  7  x
///
/// [3] and [27] are the turn-around (goal) cells, Manhattan distance 12 from the centre; cells
/// 0 and 30 are the hallway's far ends, distance 15. Along this hallway the Manhattan distance
/// from the centre is the walking distance, |i - 15| for cell i.
///
/// States: s = 4 * cell + heading, headings counter-clockwise from east (east 0, north 1, west 2,
/// south 3); a heading angle theta belongs to the sector [k pi/2 - pi/4, k pi/2 + pi/4), with
/// the boundaries at odd multiples of pi/4.
///
/// Actions (A.1.3, A.1.4; "the Turn Around action is not used"): Forward, Left (turn in place 90
/// degrees counter-clockwise), Right (clockwise), Stop. All four are applicable everywhere.
///
/// Transitions (A.1.4): the intended outcome with `success_probability` (0.925), the rest to the
/// state the patroller is in (the Stop error model, which 7.3 says the experiments use). Forward
/// into a wall, and Stop, stay put with probability 1.
///
/// Reward features (A.1.4, 16 of them), one-hot: every state-action has exactly one.
///  - 0, move forward: Forward that leaves the cell ("Has moved", section 7.2.1);
///  - X = 1..14, turn back at Manhattan distance X: a Left or Right turn, in a cell at distance X,
///    that brings the heading closer to the direction of the centre along the hallway (a quarter
///    turn from facing away to facing sideways, or from sideways to facing the centre); both
///    quarter turns of a turn-back count, so a turn-back is two steps of the feature;
///  - 15, catch-all: everything else (Stop, Forward into a wall, a turn away from the centre, any
///    turn in the centre cell, where no direction leads to the centre, and a turn in the two far
///    end cells, at distance 15, for which A.1.4 lists no feature).
/// Reconciliation with the text: A.1.4 lists "Move Forward", "Turn back at Manhattan distance X"
/// and a catch-all, 16 features, "true rewards: 1, -1 (11 times), 0.5, -1, -1, -1". With X from 1
/// to 14 those are 1 + 14 + 1 = 16 features and the 0.5 lands on X = 12. Counting X from 0 would
/// also give 16 but would put the 0.5 on the 4th horizontal state, against A.1.3, and would give
/// a feature to the centre cell, where "towards the center" has no direction. A.1.4 says the
/// features "specifically match turning towards the center point, so actions that turn away ...
/// match the catch-all", which is the rule above.
///
/// With these weights a patroller earns 1 per step walked, pays 1 for each corner turn and earns
/// 0.5 for each quarter of a turn-back at the two goal cells, so walking between them earns 23 in
/// 28 steps; turning at the far ends instead earns 26 in 34, and walking the vertical hallway
/// only 14 in 18. The optimal policy patrols between cells 3 and 27 (checked in the tests).
///
/// Transition features (section 7.3.1, issue 5): left wheel, right wheel, navigation, floor slip.
/// The text uses the first three "for all actions except stop" and floor slip everywhere; with
/// that mapping both wheels would enter every constraint together and could not be told apart,
/// yet Fig. 7.17b tells them apart and section 7.3.5 counts 4 constraints "one per action", so
/// the four actions must have four different feature sets. The mapping chosen is how a
/// differential drive uses its wheels:
///  - Forward: left wheel, right wheel, navigation, floor (both wheels drive, the planner steers);
///  - Left: right wheel, navigation, floor (a pivot turn about the left wheel: only the right one
///    drives; the planner still controls the turn to the new heading);
///  - Right: left wheel, navigation, floor (the mirror image);
///  - Stop: floor only (no wheel turns and nothing is planned, but the floor can still move it);
///  - Forward into a wall: floor only, as Stop: the planner has no way-point to go to, so no
///    wheel is driven. Its intended outcome is to stay, like Stop's.
/// Under the Stop error model a failed Stop (or blocked Forward) ends where a successful one
/// does, so its observed success rate is 1; that pins floor slip at 1 in the exact solution, and
/// the wheels and navigation remain identifiable from the other three constraints:
/// q(Forward) / q(Left) = Pr(left wheel), q(Forward) / q(Right) = Pr(right wheel).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/multi/interaction.hpp"

namespace irl {

/// The patroller's actions, in MDP action order.
enum class PatrolAction : std::int32_t { kForward = 0, kLeft = 1, kRight = 2, kStop = 3 };

/// The four heading sectors, counter-clockwise from east: sector k is centred on k pi/2.
enum class PatrolHeading : std::int32_t { kEast = 0, kNorth = 1, kWest = 2, kSouth = 3 };

/// Hallway cells of the small map.
inline constexpr std::int32_t kPatrolCells = 31;
/// Heading sectors per cell.
inline constexpr std::int32_t kPatrolHeadings = 4;
/// States: cells x headings.
inline constexpr std::int32_t kPatrolStates = kPatrolCells * kPatrolHeadings;
/// Actions: Forward, Left, Right, Stop.
inline constexpr std::int32_t kPatrolActions = 4;
/// Successor slots per state-action: the intended state and the state the patroller is in.
inline constexpr std::int32_t kPatrolSuccessors = 2;
/// Reward features: move forward, 14 turn-back distances, catch-all.
inline constexpr std::int32_t kPatrolFeatures = 16;
/// Feature index of "move forward" (Forward that leaves the cell).
inline constexpr std::int32_t kPatrolMoveForwardFeature = 0;
/// Turn-back features: feature X is "turn back at Manhattan distance X", X in [first, last].
inline constexpr std::int32_t kPatrolFirstTurnBackDistance = 1;
inline constexpr std::int32_t kPatrolLastTurnBackDistance = 14;
/// Feature index of the catch-all.
inline constexpr std::int32_t kPatrolCatchAllFeature = 15;

/// The centre cell (the "center state" of A.1.4) and the two turn-around (goal) cells, Manhattan
/// distance 12 from it; the far ends of the hallway are cells 0 and kPatrolCells - 1.
inline constexpr std::int32_t kPatrolCentreCell = 15;
inline constexpr std::array<std::int32_t, 2> kPatrolGoalCells = {3, 27};
inline constexpr std::array<std::int32_t, 2> kPatrolEndCells = {0, kPatrolCells - 1};

/// Nearby States radius of section 7.3.2, metres.
inline constexpr double kPatrolNearbyRadius = 1.0;

/// True weights of A.1.4: 1 for moving, +0.5 for turning back at distance 12, -1 for every other
/// turn-back distance and for the catch-all.
inline constexpr std::array<double, kPatrolFeatures> kPatrolTrueWeights = {
    1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, 0.5, -1.0, -1.0, -1.0};

/// A hallway cell by its integer coordinates in cell units: x east, y north, centre at (0, 0).
struct PatrolCell {
  std::int32_t x = 0;
  std::int32_t y = 0;
  friend constexpr bool operator==(const PatrolCell&, const PatrolCell&) = default;
};

/// The map: the 31 hallway cells in hallway order (see the drawing in the file comment).
inline constexpr std::array<PatrolCell, kPatrolCells> kPatrolMap = {{
    {-7, 8}, {-6, 8}, {-5, 8}, {-4, 8}, {-3, 8}, {-2, 8}, {-1, 8}, {0, 8},   // north section
    {0, 7},  {0, 6},  {0, 5},  {0, 4},  {0, 3},  {0, 2},  {0, 1},  {0, 0},   // vertical, to the centre
    {0, -1}, {0, -2}, {0, -3}, {0, -4}, {0, -5}, {0, -6}, {0, -7},           // vertical, below it
    {0, -8}, {1, -8}, {2, -8}, {3, -8}, {4, -8}, {5, -8}, {6, -8}, {7, -8},  // south section
}};

/// A position in metres.
struct PatrolPosition {
  double x = 0.0;
  double y = 0.0;
};

/// The map's scale, the dynamics and the true reward.
struct PatrolOptions {
  double success_probability = 0.925;  ///< chance that the intended outcome happens (A.1.4)
  double discount = 0.95;              ///< the text gives none; the patrol is optimal from 0.8 to 0.995
  double cell_size = 1.0;              ///< metres per cell, for positions
  std::array<double, kPatrolFeatures> true_weights = kPatrolTrueWeights;

  /// Run-time sizes of the MDP that BuildPatrolMdp writes.
  [[nodiscard]] static constexpr MdpSizes sizes() {
    return MdpSizes{kPatrolStates, kPatrolActions, kPatrolSuccessors, kPatrolFeatures};
  }
  /// kOk iff success_probability lies in [0, 1], discount in [0, 1), cell_size is positive and
  /// finite and the weights are finite; else kInvalidOptions.
  [[nodiscard]] Status Validate() const {
    bool ok = success_probability >= 0.0 && success_probability <= 1.0 && discount >= 0.0 &&
              discount < 1.0 && cell_size > 0.0 && IsFinite(cell_size);
    for (const double w : true_weights) ok = ok && IsFinite(w);
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
};

/// FixedMdp sized for the patrol map.
using PatrolMdp = FixedMdp<kPatrolStates, kPatrolActions, kPatrolSuccessors, kPatrolFeatures>;

/// The index of the cell at (x, y), or kHidden if no hallway cell is there. O(cells).
[[nodiscard]] constexpr std::int32_t PatrolCellAt(PatrolCell at) {
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    if (kPatrolMap[static_cast<std::size_t>(c)] == at) return c;
  }
  return kHidden;
}

/// The unit step of a heading in cell units: east (1, 0), north (0, 1), west (-1, 0), south (0, -1).
[[nodiscard]] constexpr PatrolCell PatrolHeadingStep(PatrolHeading heading) {
  switch (heading) {
    case PatrolHeading::kEast: return PatrolCell{1, 0};
    case PatrolHeading::kNorth: return PatrolCell{0, 1};
    case PatrolHeading::kWest: return PatrolCell{-1, 0};
    case PatrolHeading::kSouth: return PatrolCell{0, -1};
  }
  return PatrolCell{};
}

/// The hallway cell next to `cell` in direction `heading`, or kHidden if a wall is there (or the
/// cell index is out of range). O(cells).
[[nodiscard]] constexpr std::int32_t PatrolNeighbour(std::int32_t cell, PatrolHeading heading) {
  if (cell < 0 || cell >= kPatrolCells) return kHidden;
  const PatrolCell at = kPatrolMap[static_cast<std::size_t>(cell)];
  const PatrolCell step = PatrolHeadingStep(heading);
  return PatrolCellAt(PatrolCell{at.x + step.x, at.y + step.y});
}

/// Manhattan distance of a cell from the centre cell, in cells; -1 for an index out of range. O(1).
[[nodiscard]] constexpr std::int32_t PatrolCentreDistance(std::int32_t cell) {
  if (cell < 0 || cell >= kPatrolCells) return -1;
  const PatrolCell at = kPatrolMap[static_cast<std::size_t>(cell)];
  const PatrolCell centre = kPatrolMap[static_cast<std::size_t>(kPatrolCentreCell)];
  const std::int32_t dx = at.x > centre.x ? at.x - centre.x : centre.x - at.x;
  const std::int32_t dy = at.y > centre.y ? at.y - centre.y : centre.y - at.y;
  return dx + dy;
}

/// The heading (0..3) from `cell` towards its hallway neighbour nearer the centre, or kHidden in
/// the centre cell (or for an index out of range). On this map every other cell has exactly one
/// such neighbour. O(cells).
[[nodiscard]] constexpr std::int32_t PatrolHeadingToCentre(std::int32_t cell) {
  const std::int32_t distance = PatrolCentreDistance(cell);
  if (distance <= 0) return kHidden;
  for (std::int32_t h = 0; h < kPatrolHeadings; ++h) {
    const std::int32_t n = PatrolNeighbour(cell, static_cast<PatrolHeading>(h));
    if (n != kHidden && PatrolCentreDistance(n) < distance) return h;
  }
  return kHidden;
}

/// The state of a cell and heading, 4 * cell + heading, or kHidden if either is out of range. O(1).
[[nodiscard]] constexpr std::int32_t PatrolState(std::int32_t cell, PatrolHeading heading) {
  const auto h = static_cast<std::int32_t>(heading);
  if (cell < 0 || cell >= kPatrolCells || h < 0 || h >= kPatrolHeadings) return kHidden;
  return cell * kPatrolHeadings + h;
}

/// The cell of a state, or kHidden if the state is out of range. O(1).
[[nodiscard]] constexpr std::int32_t PatrolCellOf(std::int32_t state) {
  return state >= 0 && state < kPatrolStates ? state / kPatrolHeadings : kHidden;
}

/// The heading of a state (state mod 4); east for a state out of range. O(1).
[[nodiscard]] constexpr PatrolHeading PatrolHeadingOf(std::int32_t state) {
  return state >= 0 && state < kPatrolStates ? static_cast<PatrolHeading>(state % kPatrolHeadings)
                                             : PatrolHeading::kEast;
}

/// The heading after a quarter turn: Left is counter-clockwise, Right clockwise. O(1).
[[nodiscard]] constexpr PatrolHeading PatrolTurnLeft(PatrolHeading heading) {
  return static_cast<PatrolHeading>((static_cast<std::int32_t>(heading) + 1) % kPatrolHeadings);
}
[[nodiscard]] constexpr PatrolHeading PatrolTurnRight(PatrolHeading heading) {
  return static_cast<PatrolHeading>((static_cast<std::int32_t>(heading) + 3) % kPatrolHeadings);
}

/// Quarter turns between two headings, 0, 1 or 2. O(1).
[[nodiscard]] constexpr std::int32_t PatrolQuarterTurnsBetween(std::int32_t a, std::int32_t b) {
  const std::int32_t d = ((a - b) % kPatrolHeadings + kPatrolHeadings) % kPatrolHeadings;
  return d > 2 ? kPatrolHeadings - d : d;
}

/// The position of a cell's centre in metres (cell units times cell_size, centre cell at the
/// origin); (0, 0) for an index out of range. O(1).
[[nodiscard]] constexpr PatrolPosition PatrolCellPosition(const PatrolOptions& options, std::int32_t cell) {
  if (cell < 0 || cell >= kPatrolCells) return PatrolPosition{};
  const PatrolCell at = kPatrolMap[static_cast<std::size_t>(cell)];
  return PatrolPosition{static_cast<double>(at.x) * options.cell_size,
                        static_cast<double>(at.y) * options.cell_size};
}

/// The position of a state in metres: its cell's centre, whatever the heading. O(1).
[[nodiscard]] constexpr PatrolPosition PatrolStatePosition(const PatrolOptions& options, std::int32_t state) {
  return PatrolCellPosition(options, PatrolCellOf(state));
}

/// The heading sector of a direction of motion (dx, dy) in any length unit: the sector
/// [k pi/2 - pi/4, k pi/2 + pi/4) that holds its angle, so a diagonal goes to the sector
/// counter-clockwise of it (north-east is north). kHidden for the zero vector or a non-finite
/// component, when the heading cannot be told. O(1).
[[nodiscard]] inline std::int32_t PatrolHeadingOfMotion(double dx, double dy) {
  if (!IsFinite(dx) || !IsFinite(dy) || (dx == 0.0 && dy == 0.0)) return kHidden;
  if (dx > 0.0 && -dx <= dy && dy < dx) return static_cast<std::int32_t>(PatrolHeading::kEast);
  if (dy > 0.0 && -dy < dx && dx <= dy) return static_cast<std::int32_t>(PatrolHeading::kNorth);
  if (dx < 0.0 && dx < dy && dy <= -dx) return static_cast<std::int32_t>(PatrolHeading::kWest);
  return static_cast<std::int32_t>(PatrolHeading::kSouth);  // dy < 0 and dy <= dx < -dy
}

/// The heading sector of an angle in radians, counter-clockwise from east: the k with theta in
/// [k pi/2 - pi/4, k pi/2 + pi/4) modulo 2 pi. kHidden for a non-finite angle or one beyond
/// 1e15 in magnitude. O(1).
[[nodiscard]] inline std::int32_t PatrolHeadingOfAngle(double theta) {
  constexpr double kHalfPi = 1.57079632679489661923;
  if (!IsFinite(theta) || Abs(theta) > 1e15) return kHidden;
  const double t = theta / kHalfPi + 0.5;
  auto k = static_cast<std::int64_t>(t);
  if (static_cast<double>(k) > t) --k;
  return static_cast<std::int32_t>(k & 3);  // k mod 4, also for negative k (two's complement)
}

/// psi(s, a): the state `action` leads to from `state` when it succeeds. Forward moves one cell
/// along the heading, or stays if a wall is there; Left and Right turn in place; Stop stays.
/// kHidden for a state out of range. O(cells).
[[nodiscard]] constexpr std::int32_t PatrolIntendedNext(std::int32_t state, PatrolAction action) {
  const std::int32_t cell = PatrolCellOf(state);
  if (cell == kHidden) return kHidden;
  const PatrolHeading heading = PatrolHeadingOf(state);
  switch (action) {
    case PatrolAction::kForward: {
      const std::int32_t n = PatrolNeighbour(cell, heading);
      return n == kHidden ? state : PatrolState(n, heading);
    }
    case PatrolAction::kLeft: return PatrolState(cell, PatrolTurnLeft(heading));
    case PatrolAction::kRight: return PatrolState(cell, PatrolTurnRight(heading));
    case PatrolAction::kStop: return state;
  }
  return state;
}

/// The one reward feature that is 1 for (state, action), as the file comment defines them:
/// kPatrolMoveForwardFeature, a turn-back distance X in [1, 14], or kPatrolCatchAllFeature.
/// kHidden for a state out of range. O(cells).
[[nodiscard]] constexpr std::int32_t PatrolRewardFeature(std::int32_t state, PatrolAction action) {
  const std::int32_t cell = PatrolCellOf(state);
  if (cell == kHidden) return kHidden;
  const PatrolHeading heading = PatrolHeadingOf(state);
  if (action == PatrolAction::kForward) {
    return PatrolNeighbour(cell, heading) != kHidden ? kPatrolMoveForwardFeature : kPatrolCatchAllFeature;
  }
  if (action == PatrolAction::kLeft || action == PatrolAction::kRight) {
    const std::int32_t distance = PatrolCentreDistance(cell);
    const std::int32_t toward = PatrolHeadingToCentre(cell);
    if (toward == kHidden || distance < kPatrolFirstTurnBackDistance ||
        distance > kPatrolLastTurnBackDistance) {
      return kPatrolCatchAllFeature;
    }
    const PatrolHeading after =
        action == PatrolAction::kLeft ? PatrolTurnLeft(heading) : PatrolTurnRight(heading);
    const bool closer = PatrolQuarterTurnsBetween(static_cast<std::int32_t>(after), toward) <
                        PatrolQuarterTurnsBetween(static_cast<std::int32_t>(heading), toward);
    return closer ? distance : kPatrolCatchAllFeature;
  }
  return kPatrolCatchAllFeature;
}

/// One state-action of the patroller MDP: its successors (the intended outcome at the success
/// probability, the rest staying put; one slot where the two coincide or a probability is 0)
/// and its one reward feature. The single definition behind BuildPatrolMdp and PatrolMdpTables.
struct PatrolTransitionRow {
  std::int32_t count = 0;
  std::array<std::int32_t, kPatrolSuccessors> next{};
  std::array<double, kPatrolSuccessors> probability{};
  std::int32_t feature = kPatrolCatchAllFeature;
};

/// The row of (state, action) for a success probability in [0, 1]. O(cells).
[[nodiscard]] constexpr PatrolTransitionRow MakePatrolTransitionRow(double success_probability, std::int32_t state,
                                                                     PatrolAction action) {
  PatrolTransitionRow row;
  row.feature = PatrolRewardFeature(state, action);
  const std::int32_t intended = PatrolIntendedNext(state, action);
  if (intended == state) {
    row.next[0] = state;
    row.probability[0] = 1.0;
    row.count = 1;
    return row;
  }
  if (success_probability > 0.0) {
    row.next[static_cast<std::size_t>(row.count)] = intended;
    row.probability[static_cast<std::size_t>(row.count++)] = success_probability;
  }
  if (success_probability < 1.0) {
    row.next[static_cast<std::size_t>(row.count)] = state;
    row.probability[static_cast<std::size_t>(row.count++)] = 1.0 - success_probability;
  }
  return row;
}

/// Fills `mdp` with the patroller MDP of the file comment: 124 states, 4 actions, T with the
/// intended outcome at success_probability and the rest staying put (rows of one slot where the
/// two coincide), the 16 one-hot features, a uniform initial distribution. Fails with
/// kInvalidOptions, or kCapacityExceeded if the storage is smaller than PatrolOptions::sizes().
/// O(S A cells).
[[nodiscard]] inline Status BuildPatrolMdp(const PatrolOptions& options, MdpStorage& mdp) {
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(mdp.Reset(PatrolOptions::sizes(), options.discount));
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const PatrolTransitionRow row = MakePatrolTransitionRow(options.success_probability, s, static_cast<PatrolAction>(a));
      for (std::int32_t k = 0; k < row.count; ++k) {
        const auto u = static_cast<std::size_t>(k);
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, row.next[u], row.probability[u]));
      }
      IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, row.feature, 1.0));
    }
  }
  return Status::kOk;
}

/// The patroller MDP of BuildPatrolMdp as constant tables that a constant expression can fill,
/// so that an image keeps the model in read-only memory (flash) instead of RAM:
///   constexpr PatrolMdpTables kModel = MakePatrolMdpTables(PatrolOptions{});
/// Its view() is BuildPatrolMdp's, element for element (a test checks it).
struct PatrolMdpTables {
  static constexpr std::size_t kRows = static_cast<std::size_t>(kPatrolStates) * kPatrolActions;
  std::array<std::int32_t, kRows * kPatrolSuccessors> next{};
  std::array<double, kRows * kPatrolSuccessors> probability{};
  std::array<std::uint8_t, kRows> count{};
  std::array<double, kRows * kPatrolFeatures> features{};
  std::array<double, kPatrolStates> initial{};
  double discount = 0.0;
  [[nodiscard]] MdpView view() const {
    return MdpView{PatrolOptions::sizes(), discount, next, probability, count, features, initial};
  }
};

/// Fills PatrolMdpTables from `options` (which must be valid: PatrolOptions::Validate is not a
/// constant expression). Meant for constant expressions: the tables are 77 KB, returned by value,
/// which at run time on a microcontroller would land on its stack. O(S A cells).
[[nodiscard]] constexpr PatrolMdpTables MakePatrolMdpTables(const PatrolOptions& options) {
  PatrolMdpTables t;
  t.discount = options.discount;
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    t.initial[static_cast<std::size_t>(s)] = 1.0 / static_cast<double>(kPatrolStates);
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const std::size_t r = static_cast<std::size_t>(s) * kPatrolActions + static_cast<std::size_t>(a);
      const PatrolTransitionRow row = MakePatrolTransitionRow(options.success_probability, s, static_cast<PatrolAction>(a));
      for (std::size_t k = 0; k < static_cast<std::size_t>(kPatrolSuccessors); ++k) {
        const bool used = k < static_cast<std::size_t>(row.count);
        t.next[r * kPatrolSuccessors + k] = used ? row.next[k] : s;  // unused slots as MdpStorage leaves them
        t.probability[r * kPatrolSuccessors + k] = used ? row.probability[k] : 0.0;
      }
      t.count[r] = static_cast<std::uint8_t>(row.count);
      t.features[r * kPatrolFeatures + static_cast<std::size_t>(row.feature)] = 1.0;
    }
  }
  return t;
}

/// Writes the true weights into `weights` (16 entries). Fails with kInvalidArgument on another size.
[[nodiscard]] inline Status PatrolTrueWeights(const PatrolOptions& options, std::span<double> weights) {
  if (weights.size() != static_cast<std::size_t>(kPatrolFeatures)) return Status::kInvalidArgument;
  for (std::size_t f = 0; f < weights.size(); ++f) weights[f] = options.true_weights[f];
  return Status::kOk;
}

/// Writes the position in metres of every state: positions[2 s] = x, positions[2 s + 1] = y
/// (2 * 124 entries), for the Nearby States error model. Fails with kInvalidOptions or
/// kInvalidArgument (size). O(S).
[[nodiscard]] inline Status PatrolStatePositions(const PatrolOptions& options, std::span<double> positions) {
  IRL_RETURN_IF_ERROR(options.Validate());
  if (positions.size() != 2 * static_cast<std::size_t>(kPatrolStates)) return Status::kInvalidArgument;
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    const PatrolPosition p = PatrolStatePosition(options, s);
    positions[2 * static_cast<std::size_t>(s)] = p.x;
    positions[2 * static_cast<std::size_t>(s) + 1] = p.y;
  }
  return Status::kOk;
}

/// The transition features of section 7.3.1, in the order of the features file.
enum class PatrolTransitionFeature : std::int32_t {
  kLeftWheel = 0,
  kRightWheel = 1,
  kNavigation = 2,
  kFloor = 3
};

/// Number of transition features.
inline constexpr std::int32_t kPatrolTransitionFeatures = 4;

/// Their names, as the features file spells them.
inline constexpr std::array<const char*, kPatrolTransitionFeatures> kPatrolTransitionFeatureNames = {
    "left_wheel", "right_wheel", "navigation", "floor"};

/// Bit f of a transition-feature mask is set iff the state-action uses feature f.
[[nodiscard]] constexpr std::uint8_t PatrolTransitionFeatureBit(PatrolTransitionFeature feature) {
  return static_cast<std::uint8_t>(1U << static_cast<std::uint32_t>(feature));
}

/// The transition features (state, action) uses, as a bit mask, by the differential-drive
/// mapping of the file comment: Forward {left, right, navigation, floor}, Left {right,
/// navigation, floor}, Right {left, navigation, floor}, Stop and Forward into a wall {floor}.
/// 0 for a state out of range. O(cells).
[[nodiscard]] constexpr std::uint8_t PatrolTransitionFeatureMask(std::int32_t state, PatrolAction action) {
  if (PatrolCellOf(state) == kHidden) return 0;
  const std::uint8_t left = PatrolTransitionFeatureBit(PatrolTransitionFeature::kLeftWheel);
  const std::uint8_t right = PatrolTransitionFeatureBit(PatrolTransitionFeature::kRightWheel);
  const std::uint8_t navigation = PatrolTransitionFeatureBit(PatrolTransitionFeature::kNavigation);
  const std::uint8_t floor = PatrolTransitionFeatureBit(PatrolTransitionFeature::kFloor);
  switch (action) {
    case PatrolAction::kForward:
      if (PatrolIntendedNext(state, action) == state) return floor;
      return static_cast<std::uint8_t>(left | right | navigation | floor);
    case PatrolAction::kLeft: return static_cast<std::uint8_t>(right | navigation | floor);
    case PatrolAction::kRight: return static_cast<std::uint8_t>(left | navigation | floor);
    case PatrolAction::kStop: return floor;
  }
  return floor;
}

/// Writes the feature indices (ascending) that (state, action) uses into `uses` (at least 4
/// entries) and returns how many; 0 for a state out of range or a too short span. O(cells).
[[nodiscard]] constexpr std::int32_t PatrolTransitionFeatureUses(std::int32_t state, PatrolAction action,
                                                                 std::span<std::int32_t> uses) {
  if (uses.size() < static_cast<std::size_t>(kPatrolTransitionFeatures)) return 0;
  const std::uint8_t mask = PatrolTransitionFeatureMask(state, action);
  std::int32_t count = 0;
  for (std::int32_t f = 0; f < kPatrolTransitionFeatures; ++f) {
    if ((mask >> f) & 1U) uses[static_cast<std::size_t>(count++)] = f;
  }
  return count;
}

/// Writes psi and the feature mask of every state-action, row r = s * 4 + a as in the MDP:
/// intended[r] = PatrolIntendedNext, masks[r] = PatrolTransitionFeatureMask (each 496 entries).
/// Every state-action of the patrol MDP is applicable, so every row is written. Fails with
/// kInvalidArgument on another size. O(S A cells).
[[nodiscard]] inline Status PatrolTransitionFeatureTable(std::span<std::int32_t> intended,
                                                         std::span<std::uint8_t> masks) {
  const std::size_t rows = PatrolOptions::sizes().rows();
  if (intended.size() != rows || masks.size() != rows) return Status::kInvalidArgument;
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const auto r = static_cast<std::size_t>(s * kPatrolActions + a);
      intended[r] = PatrolIntendedNext(s, static_cast<PatrolAction>(a));
      masks[r] = PatrolTransitionFeatureMask(s, static_cast<PatrolAction>(a));
    }
  }
  return Status::kOk;
}

/// The three transition-feature programs of section 7.3.5 (Fig. 7.19), which solve the same
/// kind of program with 4, 124 and 496 constraints. The text: "Our scenario uses only 4
/// features and a mapping resulting in 4 constraints (one per action) ... one constraint per
/// state (9 features, 4 mapped to each state) and again such that each state-action pair had a
/// unique constraint (12 features, 4 mapped to each state-action pair)". Reading:
///  - kPerAction: the differential-drive mapping above (PatrolTransitionFeatureMask), 4
///    features; its four feature sets (Forward, Left, Right, Stop) are the 4 constraints;
///  - kPerState: 9 features; state s uses the s-th 4-element subset of the 9 in lexicographic
///    order (C(9, 4) = 126 >= 124), the same set for all four actions, so 124 constraints;
///  - kPerStateAction: 12 features; row r = 4 s + a uses the r-th 4-element subset of the 12
///    in lexicographic order for r < 495. C(12, 4) = 495, one short of 496 rows, so the last row
///    (the last state's Stop) uses the 3-element subset {9, 10, 11} instead, which no 4-element
///    set equals: 496 distinct sets, 495 of 4 features and one of 3.
enum class PatrolFeatureProgram : std::int32_t { kPerAction = 0, kPerState = 1, kPerStateAction = 2 };

/// Number of feature programs.
inline constexpr std::int32_t kPatrolFeaturePrograms = 3;

/// Features of each program: 4, 9, 12.
[[nodiscard]] constexpr std::int32_t PatrolFeatureProgramFeatures(PatrolFeatureProgram program) {
  switch (program) {
    case PatrolFeatureProgram::kPerAction: return kPatrolTransitionFeatures;
    case PatrolFeatureProgram::kPerState: return 9;
    case PatrolFeatureProgram::kPerStateAction: return 12;
  }
  return kPatrolTransitionFeatures;
}

/// Distinct feature sets (constraints when every state-action is observed): 4, 124, 496.
[[nodiscard]] constexpr std::int32_t PatrolFeatureProgramConstraints(PatrolFeatureProgram program) {
  switch (program) {
    case PatrolFeatureProgram::kPerAction: return kPatrolActions;
    case PatrolFeatureProgram::kPerState: return kPatrolStates;
    case PatrolFeatureProgram::kPerStateAction: return kPatrolStates * kPatrolActions;
  }
  return kPatrolActions;
}

/// n choose k for small n (0 if k is out of [0, n]). O(k).
[[nodiscard]] constexpr std::uint64_t PatrolChoose(std::int32_t n, std::int32_t k) {
  if (k < 0 || n < 0 || k > n) return 0;
  std::uint64_t c = 1;
  for (std::int32_t i = 1; i <= k; ++i) {
    c = c * static_cast<std::uint64_t>(n - k + i) / static_cast<std::uint64_t>(i);
  }
  return c;
}

/// The `rank`-th k-element subset of {0, ..., n - 1} in lexicographic order of the sorted
/// elements (rank 0 is {0, ..., k - 1}), as a bit mask; 0 if rank >= C(n, k) or n > 64. O(n).
[[nodiscard]] constexpr std::uint64_t PatrolSubsetOfRank(std::int32_t n, std::int32_t k, std::uint64_t rank) {
  if (n < 0 || n > 64 || k < 0 || k > n || rank >= PatrolChoose(n, k)) return 0;
  std::uint64_t mask = 0;
  std::int32_t left = k;
  for (std::int32_t e = 0; e < n && left > 0; ++e) {
    const std::uint64_t with = PatrolChoose(n - e - 1, left - 1);  // subsets whose next element is e
    if (rank < with) {
      mask |= std::uint64_t{1} << static_cast<std::uint32_t>(e);
      --left;
    } else {
      rank -= with;
    }
  }
  return mask;
}

/// The feature set of (state, action) in `program`, as a bit mask over
/// PatrolFeatureProgramFeatures(program) features (see PatrolFeatureProgram); 0 for a state out
/// of range. The intended outcome is PatrolIntendedNext in every program. O(cells).
[[nodiscard]] constexpr std::uint64_t PatrolFeatureProgramMask(PatrolFeatureProgram program, std::int32_t state,
                                                               PatrolAction action) {
  if (PatrolCellOf(state) == kHidden) return 0;
  const auto a = static_cast<std::int32_t>(action);
  if (a < 0 || a >= kPatrolActions) return 0;
  switch (program) {
    case PatrolFeatureProgram::kPerAction: return PatrolTransitionFeatureMask(state, action);
    case PatrolFeatureProgram::kPerState: return PatrolSubsetOfRank(9, 4, static_cast<std::uint64_t>(state));
    case PatrolFeatureProgram::kPerStateAction: {
      const auto row = static_cast<std::uint64_t>(state * kPatrolActions + a);
      const std::uint64_t sets = PatrolChoose(12, 4);
      return row < sets ? PatrolSubsetOfRank(12, 4, row) : (std::uint64_t{7} << 9U);
    }
  }
  return 0;
}

/// The hallway interaction of Table 6.1 on this map (sections 6.1.1, 7.1.2): two patrollers
/// interact when they are in the same cell or swap cells (place = cell), for 3 steps, and a move
/// during an interaction completes with probability 0.33 (section 6.3). The strategies, as
/// sequences of this MDP's actions: Sidestep [Forward] (squeezing past slowly), Turn left
/// [Left, Forward], Turn right [Right, Forward], Turn around [Left, Left, Forward] and Stop [Stop],
/// with Table 6.1's payoffs, whose pure equilibria are (Sidestep, Sidestep), (Sidestep, Turn
/// around), (Sidestep, Stop), (Turn around, Sidestep) and (Stop, Sidestep). Section 7.1.2 says
/// the patrollers play (Sidestep, Stop). The strategies' action sequences are chosen here: the
/// dissertation names the behaviours without saying how each maps onto the patrol actions.
struct PatrolInteraction {
  static constexpr std::int32_t kSidestep = 0;
  static constexpr std::int32_t kTurnLeft = 1;
  static constexpr std::int32_t kTurnRight = 2;
  static constexpr std::int32_t kTurnAround = 3;
  static constexpr std::int32_t kStop = 4;
  static constexpr std::array<const char*, 5> kNames = {"Sidestep", "Turn left", "Turn right", "Turn around", "Stop"};

  std::array<std::int32_t, kPatrolStates> place{};
  std::array<std::int32_t, 6> offsets{0, 1, 3, 5, 8, 9};
  std::array<std::int32_t, 9> actions{0, 1, 0, 2, 0, 1, 1, 0, 3};
  std::array<double, 50> payoffs{5, 5, 5, 1, 5, 1, 5, 5, 5, 5,  //
                                 1, 5, 1, 1, 1, 1, 1, 2, 1, 0,  //
                                 1, 5, 1, 1, 1, 1, 1, 2, 1, 0,  //
                                 5, 5, 2, 1, 2, 1, 2, 2, 2, 0,  //
                                 5, 5, 0, 1, 0, 1, 0, 2, 0, 0};
  std::int32_t length = 3;
  double completion = 0.33;

  constexpr PatrolInteraction() {
    for (std::int32_t s = 0; s < kPatrolStates; ++s) place[static_cast<std::size_t>(s)] = s / kPatrolHeadings;
  }
  /// The model for `agents` patrollers (every pair plays the game); a view of this object.
  [[nodiscard]] InteractionModel model(std::int32_t agents = 2) const {
    InteractionModel m;
    m.agents = agents;
    m.place = place;
    m.length = length;
    m.completion = completion;
    m.strategy_offsets = offsets;
    m.strategy_actions = actions;
    m.game = InteractionGame{5, payoffs};
    return m;
  }
};

}  // namespace irl
