#pragma once
/// \file
/// The patrol penetration task of chapter 7 (Algorithm 1 of appendix A.1.2) on the small map of
/// patrol.hpp: an observer L waits at a vantage point, watches two patrollers with its own limited
/// view, learns their rewards, predicts them by joint projection from where it last saw them,
/// plans a path through the patrol on a time-extended MDP, waits for the start the plan gives and
/// walks it. This header holds the parts that run on the robot, allocation-free:
///  - the observer's space as an ASCII layout compiled at compile time into fixed tables
///    (PatrolTaskMap): the hallway the patrollers walk, rooms only the observer enters, its start
///    (the vantage point) and its goal, and the order in which it sees the hallway;
///  - the detection rule (a patroller sees the cells ahead of its heading, along its row or column,
///    up to the detection distance, until a wall) as one cell set per patroller state;
///  - the discrete simulator: the patrollers' joint run (their policies, the equilibrium at
///    interactions) recorded step by step, and what the observer sees of it;
///  - the observer: the forecast of where it would be seen (joint projection, one or many
///    rollouts), the time-extended plan, and the attempt itself (RunPatrolAttempt), with the
///    learner and the clock supplied by the caller so that the computing time is charged to the
///    mission.
///
/// The dissertation's figures of the map are not in its text; what is chosen here, and why:
///  - The hallway is patrol.hpp's S (31 cells). The observer starts in a room north of cell 0,
///    the hallway's north-west end ("L is located in a corner location", section 7.2.1). From the
///    vantage point it sees the hallway from that end onwards: observability x is the first
///    round(31 x) hallway cells by walking distance from the vantage (PatrolVisibleStates).
///  - Its goal is a room east of the centre cell, so that it must walk the north section and half
///    the vertical hallway (17 steps) while the patrollers walk between cells 3 and 27. Two
///    alcoves (west of cell 11, east of cell 19) and a room north of cell 4 give it places to let
///    a patroller pass, as in Fig. 7.1, where L "chose to enter a room briefly".
///  - The observer moves one cell per step (north, east, south or west into an open cell, or it
///    stays), and its moves always succeed: its own MDP has no heading, because whether it is
///    seen depends on the patrollers' headings, not on its own.
///  - Detection (the project's settled reading of the dissertation's experiment code): seen in the
///    patroller's own cell, or ahead of its heading in its row
///    or column within the detection distance with no wall between (6 cells, section 7.3).
///    The start cell is safe: L "has obtained a vantage point from which it can observe the other
///    two robots without being detected".
///  - Forecast and plan: the forecast is, for every cell and future step, the share of the
///    projections in which a patroller sees the cell. The plan maximises the expected return of
///    the time-extended MDP: moving into a cell seen with probability p ends the attempt with
///    -10 (the detection reward of section 7.1.1) with probability p; reaching the goal unseen
///    ends it with +10; a step is discounted by 0.99, so of two safe plans the earlier arrival is
///    preferred. With one projection p is 0 or 1 and this is the dissertation's MDP. The plan also
///    keeps, for every step, the value of leaving the start then (PatrolPlan::leave). By default
///    (PatrolStartRule::kBestValue) the observer leaves when the plan's own policy does, which
///    maximises the discounted value over every start, as Algorithm 1's loop keeps the start of
///    the best value. kEarliestPositive leaves at the earliest step whose value is positive: with
///    one projection that is the earliest start the forecast calls safe, but with many it takes
///    the first start with more than about even odds, and on the small map it reaches the goal
///    less often (tests/host/patrol_attempt_test.cpp).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/domains/patrol.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"
#include "irl/solvers/policy_evaluation.hpp"
#include "irl/solvers/value_iteration.hpp"

namespace irl {

/// Most cells an observer's space may have, and the words of a cell set.
inline constexpr std::int32_t kPatrolTaskMaxCells = 128;
inline constexpr std::int32_t kPatrolCellSetWords = kPatrolTaskMaxCells / 64;
/// Largest layout, in characters per row and rows.
inline constexpr std::int32_t kPatrolLayoutMaxWidth = 32;
inline constexpr std::int32_t kPatrolLayoutMaxHeight = 32;
/// Moves of the observer: stay, then north, east, south, west.
inline constexpr std::int32_t kPatrolObserverMoves = 5;

/// The small map's observer space, north (y = 9) at the top, x from -8 (west) to 8 (east): '#'
/// wall, '.' hallway (patroller cells, which must be patrol.hpp's kPatrolMap), 'o' room (the
/// observer's only), 'S' the observer's start and vantage point, 'X' its goal.
inline constexpr std::array<const char*, 19> kPatrolSmallLayout = {{
    "#S###o###########",  // y =  9: the vantage room north of cell 0, a room north of cell 4
    "#........########",  // y =  8: the north section, cells 0..7
    "########.########",  // y =  7
    "########.########",  // y =  6
    "########.########",  // y =  5
    "#######o.########",  // y =  4: an alcove west of cell 11
    "########.########",  // y =  3
    "########.########",  // y =  2
    "########.########",  // y =  1
    "########.X#######",  // y =  0: the centre cell 15 and the goal room east of it
    "########.########",  // y = -1
    "########.########",  // y = -2
    "########.########",  // y = -3
    "########.o#######",  // y = -4: an alcove east of cell 19
    "########.########",  // y = -5
    "########.########",  // y = -6
    "########.########",  // y = -7
    "########........#",  // y = -8: the south section, cells 23..30
    "#################",  // y = -9
}};
/// Map coordinates of the layout's first character (row 0, column 0).
inline constexpr PatrolCell kPatrolSmallLayoutOrigin = {-8, 9};

/// A set of observer cells, one bit each.
struct PatrolCellSet {
  std::array<std::uint64_t, kPatrolCellSetWords> words{};
  constexpr void Insert(std::int32_t cell) {
    words[static_cast<std::size_t>(cell / 64)] |= std::uint64_t{1} << static_cast<std::uint32_t>(cell % 64);
  }
  [[nodiscard]] constexpr bool Contains(std::int32_t cell) const {
    return ((words[static_cast<std::size_t>(cell / 64)] >> static_cast<std::uint32_t>(cell % 64)) & 1U) != 0;
  }
  constexpr void Merge(const PatrolCellSet& other) {
    for (std::size_t w = 0; w < words.size(); ++w) words[w] |= other.words[w];
  }
};

/// The observer's space compiled from a layout: its cells (open characters) in row-major
/// order, their coordinates and neighbours, which hallway cell each is, and the start and goal.
struct PatrolTaskMap {
  std::int32_t cells = 0;
  std::int32_t start = kHidden;  ///< observer cell of 'S'
  std::int32_t goal = kHidden;   ///< observer cell of 'X'
  std::int32_t detection_distance = 6;
  std::array<PatrolCell, kPatrolTaskMaxCells> at{};
  /// neighbour[c * 4 + d]: the observer cell north, east, south, west (d = 0..3) of c, or kHidden.
  std::array<std::int32_t, 4 * kPatrolTaskMaxCells> neighbour{};
  /// The patroller (hallway) cell of observer cell c, or kHidden for a room.
  std::array<std::int32_t, kPatrolTaskMaxCells> hallway{};
  /// The observer cell of each hallway cell.
  std::array<std::int32_t, kPatrolCells> of_hallway{};
  /// Hallway cells in the order the observer sees them from its vantage (walking distance, then index).
  std::array<std::int32_t, kPatrolCells> view_order{};
  /// kOk, or what is wrong with the layout (kInvalidArgument).
  Status status = Status::kOk;

  /// The observer cell at map coordinates, or kHidden (a wall or off the map). O(cells).
  [[nodiscard]] constexpr std::int32_t CellAt(PatrolCell p) const {
    for (std::int32_t c = 0; c < cells; ++c) {
      if (at[static_cast<std::size_t>(c)] == p) return c;
    }
    return kHidden;
  }
  /// The observer cell after move m (0 stay, 1..4 north, east, south, west) from c, or kHidden
  /// into a wall. O(1).
  [[nodiscard]] constexpr std::int32_t Move(std::int32_t c, std::int32_t m) const {
    return m == 0 ? c : neighbour[static_cast<std::size_t>(c * 4 + m - 1)];
  }
};

namespace detail {

/// The layout's character at map coordinates p, or '#' off the layout.
template <std::size_t kRows>
constexpr char PatrolLayoutChar(const std::array<const char*, kRows>& rows, PatrolCell origin, PatrolCell p) {
  const std::int32_t row = origin.y - p.y;
  const std::int32_t column = p.x - origin.x;
  if (row < 0 || row >= static_cast<std::int32_t>(kRows) || column < 0) return '#';
  const char* line = rows[static_cast<std::size_t>(row)];
  for (std::int32_t i = 0; i < column; ++i) {
    if (line[i] == '\0') return '#';
  }
  return line[column] == '\0' ? '#' : line[column];
}

}  // namespace detail

/// Compiles a layout into a PatrolTaskMap. The result's status is kInvalidArgument if a row is
/// longer than kPatrolLayoutMaxWidth, a character is not one of "#.oSX", there is not exactly one
/// 'S' and one 'X', there are more than kPatrolTaskMaxCells open cells, the '.' cells are not
/// exactly kPatrolMap's hallway, or some hallway cell cannot be reached from the start.
/// O(rows width cells).
template <std::size_t kRows>
[[nodiscard]] constexpr PatrolTaskMap CompilePatrolLayout(const std::array<const char*, kRows>& rows, PatrolCell origin,
                                                          std::int32_t detection_distance) {
  PatrolTaskMap map;
  map.detection_distance = detection_distance;
  map.hallway.fill(kHidden);
  map.of_hallway.fill(kHidden);
  map.neighbour.fill(kHidden);
  const auto fail = [&map]() {
    map.status = Status::kInvalidArgument;
    return map;
  };
  if (kRows > static_cast<std::size_t>(kPatrolLayoutMaxHeight) || detection_distance < 0) return fail();
  std::int32_t hallway_cells = 0;
  for (std::size_t r = 0; r < kRows; ++r) {
    const char* line = rows[r];
    for (std::int32_t column = 0; line[column] != '\0'; ++column) {
      if (column >= kPatrolLayoutMaxWidth) return fail();
      const char ch = line[column];
      if (ch == '#') continue;
      if (ch != '.' && ch != 'o' && ch != 'S' && ch != 'X') return fail();
      if (map.cells >= kPatrolTaskMaxCells) return fail();
      const PatrolCell p{origin.x + column, origin.y - static_cast<std::int32_t>(r)};
      const std::int32_t c = map.cells++;
      map.at[static_cast<std::size_t>(c)] = p;
      if (ch == 'S') {
        if (map.start != kHidden) return fail();
        map.start = c;
      } else if (ch == 'X') {
        if (map.goal != kHidden) return fail();
        map.goal = c;
      } else if (ch == '.') {
        const std::int32_t h = PatrolCellAt(p);
        if (h == kHidden) return fail();
        map.hallway[static_cast<std::size_t>(c)] = h;
        map.of_hallway[static_cast<std::size_t>(h)] = c;
        ++hallway_cells;
      }
    }
  }
  if (map.start == kHidden || map.goal == kHidden || hallway_cells != kPatrolCells) return fail();
  constexpr std::array<PatrolCell, 4> kSteps = {{{0, 1}, {1, 0}, {0, -1}, {-1, 0}}};
  for (std::int32_t c = 0; c < map.cells; ++c) {
    const PatrolCell p = map.at[static_cast<std::size_t>(c)];
    for (std::size_t d = 0; d < 4; ++d) {
      const PatrolCell q{p.x + kSteps[d].x, p.y + kSteps[d].y};
      if (detail::PatrolLayoutChar(rows, origin, q) != '#') {
        map.neighbour[static_cast<std::size_t>(c) * 4 + d] = map.CellAt(q);
      }
    }
  }
  // Walking distances from the start, breadth first, for the view order.
  std::array<std::int32_t, kPatrolTaskMaxCells> distance{};
  std::array<std::int32_t, kPatrolTaskMaxCells> queue{};
  distance.fill(-1);
  std::int32_t head = 0;
  std::int32_t tail = 0;
  distance[static_cast<std::size_t>(map.start)] = 0;
  queue[static_cast<std::size_t>(tail++)] = map.start;
  while (head < tail) {
    const std::int32_t c = queue[static_cast<std::size_t>(head++)];
    for (std::int32_t m = 1; m < kPatrolObserverMoves; ++m) {
      const std::int32_t n = map.Move(c, m);
      if (n == kHidden || distance[static_cast<std::size_t>(n)] >= 0) continue;
      distance[static_cast<std::size_t>(n)] = distance[static_cast<std::size_t>(c)] + 1;
      queue[static_cast<std::size_t>(tail++)] = n;
    }
  }
  std::int32_t placed = 0;
  for (std::int32_t d = 0; d < map.cells && placed < kPatrolCells; ++d) {
    for (std::int32_t h = 0; h < kPatrolCells; ++h) {
      if (distance[static_cast<std::size_t>(map.of_hallway[static_cast<std::size_t>(h)])] == d) {
        map.view_order[static_cast<std::size_t>(placed++)] = h;
      }
    }
  }
  if (placed != kPatrolCells || distance[static_cast<std::size_t>(map.goal)] < 0) return fail();
  return map;
}

/// The small map's task: kPatrolSmallLayout, detection distance 6 cells (section 7.3).
inline constexpr PatrolTaskMap kPatrolSmallTask = CompilePatrolLayout(kPatrolSmallLayout, kPatrolSmallLayoutOrigin, 6);
static_assert(kPatrolSmallTask.status == Status::kOk, "the small map's layout must compile");

/// The observer cells that a patroller in `state` sees: its own cell, and along its heading the
/// next `map.detection_distance` cells up to the first wall. Empty for a state out of range. O(distance).
[[nodiscard]] constexpr PatrolCellSet PatrolSeenCells(const PatrolTaskMap& map, std::int32_t state) {
  PatrolCellSet seen;
  const std::int32_t cell = PatrolCellOf(state);
  if (cell == kHidden) return seen;
  std::int32_t c = map.of_hallway[static_cast<std::size_t>(cell)];
  seen.Insert(c);
  // Headings east, north, west, south are neighbour slots 1, 0, 3, 2.
  constexpr std::array<std::int32_t, 4> kSlot = {1, 0, 3, 2};
  const std::int32_t slot = kSlot[static_cast<std::size_t>(PatrolHeadingOf(state))];
  for (std::int32_t k = 0; k < map.detection_distance; ++k) {
    c = map.neighbour[static_cast<std::size_t>(c * 4 + slot)];
    if (c == kHidden) break;
    seen.Insert(c);
  }
  return seen;
}

/// What each patroller state sees (PatrolSeenCells), as a table.
struct PatrolViewTable {
  std::array<PatrolCellSet, kPatrolStates> seen{};
  constexpr explicit PatrolViewTable(const PatrolTaskMap& map) {
    for (std::int32_t s = 0; s < kPatrolStates; ++s) seen[static_cast<std::size_t>(s)] = PatrolSeenCells(map, s);
  }
};

/// Marks in `visible` (one flag per patroller state, 124) the states the observer sees from its
/// vantage at `observability` in [0, 1]: every heading of the first round(31 observability)
/// hallway cells of map.view_order. Fails with kInvalidArgument on a size or an observability
/// outside [0, 1]. O(S).
[[nodiscard]] inline Status PatrolVisibleStates(const PatrolTaskMap& map, double observability,
                                                std::span<std::uint8_t> visible) {
  if (visible.size() != static_cast<std::size_t>(kPatrolStates) || !(observability >= 0.0) || !(observability <= 1.0)) {
    return Status::kInvalidArgument;
  }
  const auto count = static_cast<std::int32_t>(observability * kPatrolCells + 0.5);
  for (std::uint8_t& v : visible) v = 0;
  for (std::int32_t k = 0; k < count; ++k) {
    const std::int32_t cell = map.view_order[static_cast<std::size_t>(k)];
    for (std::int32_t h = 0; h < kPatrolHeadings; ++h) visible[static_cast<std::size_t>(cell * kPatrolHeadings + h)] = 1;
  }
  return Status::kOk;
}

/// The patrollers' run over a mission, step by step, in caller storage: agent i's state and
/// action at step t are states[i * steps + t], actions[i * steps + t].
struct PatrolMissionView {
  std::int32_t agents = 0;
  std::int32_t steps = 0;
  std::span<std::int32_t> states{};
  std::span<std::int32_t> actions{};
  [[nodiscard]] std::int32_t State(std::int32_t agent, std::int32_t t) const {
    return states[static_cast<std::size_t>(agent) * static_cast<std::size_t>(steps) + static_cast<std::size_t>(t)];
  }
  [[nodiscard]] std::int32_t Action(std::int32_t agent, std::int32_t t) const {
    return actions[static_cast<std::size_t>(agent) * static_cast<std::size_t>(steps) + static_cast<std::size_t>(t)];
  }
};

/// Simulates the patrollers for `warmup` steps (not recorded: they settle onto their routes
/// from the start distribution of their samplers) and then `mission.steps` recorded steps, by
/// SimulateJointEpisode: each agent's policy, its strategy of `agents.profile` at interactions.
/// Fails with kInvalidArgument on sizes. O((warmup + steps) (N^2 + N (A + K))).
[[nodiscard]] inline Status SimulatePatrolMission(const InteractionModel& model, const JointAgents& agents,
                                                  std::int32_t warmup, Rng& rng, PatrolMissionView mission) {
  const auto width = static_cast<std::size_t>(model.agents);
  const auto steps = static_cast<std::size_t>(mission.steps);
  if (mission.agents != model.agents || model.agents < 1 || model.agents > kMaxAgents || mission.steps < 1 ||
      warmup < 0 || mission.states.size() != width * steps || mission.actions.size() != width * steps) {
    return Status::kInvalidArgument;
  }
  std::int32_t start[kMaxAgents];
  std::int32_t length[kMaxAgents];
  for (std::size_t i = 0; i < width; ++i) {
    start[i] = kHidden;
    length[i] = warmup + mission.steps;
  }
  return SimulateJointEpisode(model, agents, std::span<const std::int32_t>(start, width),
                              std::span<const std::int32_t>(length, width), rng,
                              [&](int agent, std::int32_t t, Step step, bool) {
                                if (t < warmup) return;
                                const std::size_t k = static_cast<std::size_t>(agent) * steps +
                                                      static_cast<std::size_t>(t - warmup);
                                mission.states[k] = step.state;
                                mission.actions[k] = step.action;
                              });
}

/// Appends to `set` one joint trajectory (one part per agent, agent order) of the mission's
/// steps [from, to): a step whose state `visible` marks keeps its state and action, the others are
/// hidden. The action of a seen step is the one the patroller took: the conversion of percepts to
/// trajectories is taken to tell it from the poses. Fails with kInvalidArgument on a range or size.
/// O(N (to - from)).
[[nodiscard]] inline Status ObservePatrolMission(const PatrolMissionView& mission, std::span<const std::uint8_t> visible,
                                                 std::int32_t from, std::int32_t to, TrajectoryStorage& set) {
  if (from < 0 || to <= from || to > mission.steps || visible.size() != static_cast<std::size_t>(kPatrolStates)) {
    return Status::kInvalidArgument;
  }
  for (std::int32_t i = 0; i < mission.agents; ++i) {
    IRL_RETURN_IF_ERROR(set.Begin(i));
    for (std::int32_t t = from; t < to; ++t) {
      const std::int32_t s = mission.State(i, t);
      IRL_RETURN_IF_ERROR(set.Append(visible[static_cast<std::size_t>(s)] != 0 ? Step{s, mission.Action(i, t)} : Step{}));
    }
  }
  return Status::kOk;
}

/// Where and when an agent was last seen.
struct PatrolSighting {
  std::int32_t step = -1;  ///< -1: never seen
  std::int32_t state = kHidden;
};

/// The last step before `before` at which `agent` was in a visible state. O(before).
[[nodiscard]] inline PatrolSighting LastPatrolSighting(const PatrolMissionView& mission,
                                                       std::span<const std::uint8_t> visible, std::int32_t agent,
                                                       std::int32_t before) {
  const std::int32_t last = before < mission.steps ? before : mission.steps;
  for (std::int32_t t = last - 1; t >= 0; --t) {
    const std::int32_t s = mission.State(agent, t);
    if (visible[static_cast<std::size_t>(s)] != 0) return PatrolSighting{t, s};
  }
  return PatrolSighting{};
}

/// The last step before `before` at which agent i's part of an observed joint trajectory (part i
/// of `observed`, the layout ObservePatrolMission writes) has its state seen: what the observer
/// knows of the agent when it has only what it saw. Never seen (or no such part): step -1.
/// O(before).
[[nodiscard]] inline PatrolSighting LastPatrolSighting(const TrajectoryStorage& observed, std::int32_t agent,
                                                       std::int32_t before) {
  if (agent < 0 || agent >= observed.size()) return PatrolSighting{};
  const std::span<const Step> part = observed.Trajectory(agent);
  const auto last = before < 0 ? std::size_t{0} : (static_cast<std::size_t>(before) < part.size() ? static_cast<std::size_t>(before) : part.size());
  for (std::size_t t = last; t-- > 0;) {
    if (part[t].state_observed()) return PatrolSighting{static_cast<std::int32_t>(t), part[t].state};
  }
  return PatrolSighting{};
}

/// The forecast: seen[k * cells + c] counts the projections in which a patroller sees observer
/// cell c at step now + k, k = 0..horizon.
struct PatrolForecast {
  std::int32_t cells = 0;
  std::int32_t horizon = 0;
  std::int32_t rollouts = 0;
  std::span<std::uint32_t> seen{};
  /// Optional, N x (horizon + 1): agent i's state at step now + k in the first projection is
  /// positions[i * (horizon + 1) + k] (kHidden while it has not entered); empty: not recorded.
  std::span<std::int32_t> positions{};
  [[nodiscard]] double Probability(std::int32_t k, std::int32_t c) const {
    if (rollouts == 0) return 0.0;
    return static_cast<double>(seen[static_cast<std::size_t>(k) * static_cast<std::size_t>(cells) +
                                    static_cast<std::size_t>(c)]) /
           static_cast<double>(rollouts);
  }
};

/// Joint projection (Predict of Algorithm 1) from the sightings: in each of `rollouts` runs, agent
/// i enters at its sighting's step in its sighting's state (one never seen enters at step 0,
/// drawn from its sampler's start distribution), then acts by its sampler's policy; with
/// `interactions` the agents interact by `model` and play `agents.profile`, without they move
/// independently (mIRL*, which models no interaction). With `profile_thresholds` (E quantised
/// weights, QuantiseWeights) each run first draws one of the E profiles of `profiles` (E x N) and
/// plays it instead: the mixture over equilibria of mIRL*+Int. From step `now` to now + horizon the cells
/// the agents see are counted into the forecast. Sightings must be before `now`. Fails with
/// kInvalidArgument on sizes. O(rollouts (now - first sighting + horizon) N (N + A + K + distance)).
[[nodiscard]] inline Status ForecastPatrol(const InteractionModel& model, const JointAgents& agents, bool interactions,
                                           const PatrolViewTable& views, std::span<const PatrolSighting> sightings,
                                           std::int32_t now, std::int32_t rollouts, Rng& rng, PatrolForecast& forecast,
                                           std::span<const std::int32_t> profiles = {},
                                           std::span<const std::uint32_t> profile_thresholds = {}) {
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  const bool mixture = !profile_thresholds.empty();
  if (mixture && profiles.size() != profile_thresholds.size() * width) return Status::kInvalidArgument;
  for (const std::int32_t k : profiles) {
    if (k < 0 || k >= model.strategies()) return Status::kInvalidArgument;
  }
  if (n < 1 || n > kMaxAgents || sightings.size() != width || agents.mdps.size() != width ||
      agents.samplers.size() != width || (interactions && !mixture && agents.profile.size() != width) || rollouts < 1 ||
      now < 0 || forecast.horizon < 0 || forecast.cells < 1 ||
      forecast.seen.size() != static_cast<std::size_t>(forecast.horizon + 1) * static_cast<std::size_t>(forecast.cells) ||
      (!forecast.positions.empty() && forecast.positions.size() != width * static_cast<std::size_t>(forecast.horizon + 1))) {
    return Status::kInvalidArgument;
  }
  std::int32_t first = now;
  for (const PatrolSighting& s : sightings) {
    if (s.step >= now || (s.step >= 0 && (s.state < 0 || s.state >= kPatrolStates))) return Status::kInvalidArgument;
    const std::int32_t enters = s.step >= 0 ? s.step : 0;
    first = enters < first ? enters : first;
  }
  for (std::uint32_t& v : forecast.seen) v = 0;
  forecast.rollouts = rollouts;
  const std::uint32_t complete = BernoulliThreshold(model.completion);
  const auto cells = static_cast<std::size_t>(forecast.cells);
  for (std::int32_t r = 0; r < rollouts; ++r) {
    const std::int32_t* profile = agents.profile.data();
    if (mixture) profile = profiles.data() + SampleQuantised(profile_thresholds, rng) * width;
    JointState x;
    for (std::size_t i = 0; i < width; ++i) {
      x.active[i] = false;
      x.interaction_step[i] = -1;
      x.before[i] = kHidden;
    }
    for (std::int32_t t = first;; ++t) {
      for (std::size_t i = 0; i < width; ++i) {
        const PatrolSighting& s = sightings[i];
        const std::int32_t enters = s.step >= 0 ? s.step : 0;
        if (t != enters) continue;
        const MdpView& mdp = agents.mdps[i];
        x.state[i] = s.step >= 0 ? s.state
                                 : static_cast<std::int32_t>(SampleQuantised(
                                       agents.samplers[i].initial.first(static_cast<std::size_t>(mdp.num_states())), rng));
        x.before[i] = kHidden;
        x.interaction_step[i] = -1;
        x.active[i] = true;
      }
      if (t >= now) {
        PatrolCellSet seen;
        for (std::size_t i = 0; i < width; ++i) {
          if (x.active[i]) seen.Merge(views.seen[static_cast<std::size_t>(x.state[i])]);
        }
        std::uint32_t* row = forecast.seen.data() + static_cast<std::size_t>(t - now) * cells;
        for (std::size_t c = 0; c < cells; ++c) {
          if (seen.Contains(static_cast<std::int32_t>(c))) ++row[c];
        }
        if (r == 0 && !forecast.positions.empty()) {
          const auto span = static_cast<std::size_t>(forecast.horizon + 1);
          for (std::size_t i = 0; i < width; ++i) {
            forecast.positions[i * span + static_cast<std::size_t>(t - now)] = x.active[i] ? x.state[i] : kHidden;
          }
        }
      }
      if (t >= now + forecast.horizon) break;
      if (interactions) StartInteractions(model, x);
      for (std::size_t i = 0; i < width; ++i) {
        if (!x.active[i]) continue;
        // Without interactions there may be no profile; no agent then interacts.
        const std::int32_t strategy = profile != nullptr ? profile[i] : 0;
        const std::int32_t a = detail::JointAgentAction(model, agents.mdps[i], agents.samplers[i], strategy, x, i, rng);
        detail::MoveJointAgent(model, agents.mdps[i], agents.samplers[i], complete, a, x, i, rng);
      }
    }
  }
  return Status::kOk;
}

/// The time-extended MDP's rewards (section 7.1.1) and discount.
struct PatrolPlanOptions {
  double goal_reward = 10.0;
  double detection_reward = -10.0;
  double discount = 0.99;  ///< per step; prefers the earlier of two safe arrivals
  [[nodiscard]] Status Validate() const {
    return IsFinite(goal_reward) && goal_reward > 0.0 && IsFinite(detection_reward) && detection_reward <= 0.0 &&
                   discount > 0.0 && discount <= 1.0
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// The plan: value[k * cells + c] of being unseen in cell c at step now + k (k = 0..horizon), and
/// move[k * cells + c] (k < horizon) the move (0 stay, 1..4 north, east, south, west) that attains
/// it; leave[k] (k < horizon) the value of leaving the start at step now + k by leave_move[k],
/// the best move out of it (-1e300 if the start has no way out).
struct PatrolPlan {
  std::int32_t cells = 0;
  std::int32_t horizon = 0;
  std::span<double> value{};
  std::span<std::int8_t> move{};
  std::span<double> leave{};
  std::span<std::int8_t> leave_move{};
  [[nodiscard]] double Value(std::int32_t k, std::int32_t c) const {
    return value[static_cast<std::size_t>(k) * static_cast<std::size_t>(cells) + static_cast<std::size_t>(c)];
  }
  [[nodiscard]] std::int32_t Move(std::int32_t k, std::int32_t c) const {
    return move[static_cast<std::size_t>(k) * static_cast<std::size_t>(cells) + static_cast<std::size_t>(c)];
  }
};

/// Solves the time-extended MDP by backward induction over the forecast's horizon: arriving in
/// cell c' at step k + 1 is seen with the forecast's probability p (0 at the start cell) and
/// earns the detection reward then; unseen, the goal earns the goal reward and ends the attempt,
/// any other cell continues; the value after the horizon is 0. Ties go to the first move in the
/// order stay, north, east, south, west. Fails with kInvalidArgument or kInvalidOptions. O(horizon cells).
[[nodiscard]] inline Status PlanPatrolPenetration(const PatrolTaskMap& map, const PatrolForecast& forecast,
                                                  const PatrolPlanOptions& options, PatrolPlan& plan) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto cells = static_cast<std::size_t>(map.cells);
  const auto horizon = static_cast<std::size_t>(forecast.horizon);
  if (forecast.cells != map.cells || forecast.horizon < 1 || plan.cells != map.cells ||
      plan.horizon != forecast.horizon || plan.value.size() != (horizon + 1) * cells ||
      plan.move.size() != horizon * cells || plan.leave.size() != horizon || plan.leave_move.size() != horizon) {
    return Status::kInvalidArgument;
  }
  for (std::size_t c = 0; c < cells; ++c) plan.value[horizon * cells + c] = 0.0;
  for (std::size_t k = horizon; k-- > 0;) {
    for (std::int32_t c = 0; c < map.cells; ++c) {
      double best = -1e300;
      std::int32_t best_move = 0;
      double leave = -1e300;
      std::int32_t leave_move = 0;
      for (std::int32_t m = 0; m < kPatrolObserverMoves; ++m) {
        const std::int32_t to = map.Move(c, m);
        if (to == kHidden) continue;
        const double p = to == map.start ? 0.0 : forecast.Probability(static_cast<std::int32_t>(k + 1), to);
        const double unseen = to == map.goal ? options.goal_reward
                                             : options.discount * plan.value[(k + 1) * cells + static_cast<std::size_t>(to)];
        const double q = p * options.detection_reward + (1.0 - p) * unseen;
        if (q > best) {
          best = q;
          best_move = m;
        }
        if (m > 0 && q > leave) {
          leave = q;
          leave_move = m;
        }
      }
      if (c == map.start) {
        plan.leave[k] = leave;
        plan.leave_move[k] = static_cast<std::int8_t>(leave_move);
      }
      plan.value[k * cells + static_cast<std::size_t>(c)] = best;
      plan.move[k * cells + static_cast<std::size_t>(c)] = static_cast<std::int8_t>(best_move);
    }
  }
  return Status::kOk;
}

/// How an attempt ended.
struct PatrolAttemptOutcome {
  bool goal_reached = false;
  bool detected = false;
  bool timed_out = false;
  double mission_seconds = 0.0;    ///< mission time when the attempt ended
  double learning_seconds = 0.0;   ///< measured by the clock (unscaled)
  double planning_seconds = 0.0;   ///< forecasts and plans, measured (unscaled)
  std::int32_t plans = 0;          ///< forecasts and plans made
  std::int32_t first_forecast_step = -1;  ///< mission step of the first forecast (after learning)
  std::int32_t start_step = -1;    ///< mission step at which the observer left its start
  std::int32_t end_step = -1;      ///< mission step of the goal, the detection, or the time limit
  std::int32_t observer_cells[512]{};  ///< the observer's cell at steps start_step + 1 .. end_step (capped)
  std::int32_t path_length = 0;
  Status learner_status = Status::kOk;  ///< what the learner returned (an attempt goes on without its answer)
};

/// Walks `plan` from the start at mission step origin + k0 (plan step k0) and judges it against
/// the patrollers' true run: the observer is seen in a cell (not its start) that a patroller sees
/// at the same step. With `depart` >= k0 it waits at the start until plan step `depart` and
/// leaves by plan.leave_move[depart]; with depart < 0 it follows the plan's moves from k0. After
/// leaving it follows the plan's moves. Ends at the goal, at a detection, or timed out when the
/// mission's time limit (`limit` steps, end_step = limit) or the plan's horizon runs out. O(horizon N).
inline void ExecutePatrolPlan(const PatrolTaskMap& map, const PatrolViewTable& views, const PatrolMissionView& mission,
                              const PatrolPlan& plan, std::int32_t origin, std::int32_t k0, std::int32_t limit,
                              PatrolAttemptOutcome& out, std::int32_t depart = -1) {
  std::int32_t c = map.start;
  out.path_length = 0;
  const std::int32_t last = limit < mission.steps ? limit : mission.steps;
  for (std::int32_t k = k0; k < plan.horizon; ++k) {
    const std::int32_t t = origin + k + 1;
    if (t >= last) {
      out.timed_out = true;
      out.end_step = last;
      return;
    }
    std::int32_t m = plan.Move(k, c);
    if (c == map.start && depart >= 0) m = k < depart ? 0 : plan.leave_move[static_cast<std::size_t>(k)];
    const std::int32_t to = map.Move(c, m);
    if (to == kHidden) {  // a leave move of a start without a way out
      out.timed_out = true;
      out.end_step = t;
      return;
    }
    if (c == map.start && to != map.start && out.start_step < 0) out.start_step = t - 1;
    c = to;
    if (out.start_step >= 0 && out.path_length < static_cast<std::int32_t>(sizeof(out.observer_cells) / sizeof(std::int32_t))) {
      out.observer_cells[out.path_length++] = c;
    }
    if (c != map.start) {
      for (std::int32_t i = 0; i < mission.agents; ++i) {
        if (views.seen[static_cast<std::size_t>(mission.State(i, t))].Contains(c)) {
          out.detected = true;
          out.end_step = t;
          return;
        }
      }
    }
    if (c == map.goal) {
      out.goal_reached = true;
      out.end_step = t;
      return;
    }
  }
  out.timed_out = true;
  out.end_step = origin + plan.horizon < last ? origin + plan.horizon : last;
}

/// The independent random streams of one attempt's seed: the patrollers' run, the observer (its
/// forecasts and the Random baseline's wait) and the learner. `irl patrol --seed N` and the
/// firmware program draw from PatrolStreamSeed(N, stream), so that both see the same attempt.
inline constexpr std::uint64_t kPatrolStreamMission = 1;
inline constexpr std::uint64_t kPatrolStreamObserver = 2;
inline constexpr std::uint64_t kPatrolStreamLearner = 3;
[[nodiscard]] constexpr std::uint64_t PatrolStreamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (stream * 0x9E3779B97F4A7C15ULL);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ULL;
  x ^= x >> 29;
  return x;
}

/// Multi-agent Hidden Data EM as the observer runs it (section 7.2): at most this many EM
/// iterations (3 with three-step blocks), and the M-step's Gaussian prior of this precision
/// (MaxEntOptions::l2). 0.03, not the library's 3: the observer has one 90-step trajectory per
/// patroller, and the prior of 3 shrinks the weights until the predicted patrollers walk the
/// vertical hallway only. Chosen from hdem-gibbs on seeds 1-20 at observability 0.5 after 180 s
/// (goal reached 1, 7, 12, 8, 6 of 20 for 3, 0.3, 0.03, 0.003, 0) and checked on seeds 21-40
/// (6 of 20 for 0.03, 2 for 3). `irl patrol` and the firmware program share them.
inline constexpr int kPatrolHiddenDataEmIterations = 7;
/// The Nelder-Mead iterations the observer's mIRL* methods (mIRL*, +ne, +Int, the fixed- and
/// learned-T ones) run at most: section 7.1.5 limits mIRL*+Int to 125. On the observations of
/// seeds 1 to 12 at observability 0.5 after 180 s, mIRL*+Int's mean learned behaviour accuracy
/// is 0.889 under the limit and 0.885 with only the search's budget of 1500 evaluations, which
/// it spends (1448 on average) where the limit stops it after 421; over 20 attempts
/// (`irl patrol --method mirl-star-int --rollouts 64 --no-clock --trials 20 --seed 1`) it
/// reaches the goal 3 times under the limit and 4 without, with mean accuracies 0.878 and 0.879.
/// `irl patrol` and the firmware program share it.
inline constexpr int kPatrolMirlStarIterations = 125;
/// The success probability of a sound wheel or of navigation, and of the floor, when the
/// patrollers' transition functions are built from transition features (R15, a damaged wheel):
/// Forward then succeeds with 0.98^3 0.99 = 0.93, about the map's 0.925, a turn with
/// 0.98^2 0.99 = 0.95.
inline constexpr double kPatrolSoundWheel = 0.98;
inline constexpr double kPatrolSoundFloor = 0.99;
inline constexpr int kPatrolHiddenDataEmMultiStepIterations = 3;
inline constexpr double kPatrolHiddenDataEmL2 = 0.03;

/// When the observer leaves its start, given a plan (see the file comment).
enum class PatrolStartRule : std::uint8_t {
  kEarliestPositive,  ///< the earliest step at which leaving has a positive value
  kBestValue,         ///< when the plan's own policy leaves (the best discounted value)
};

/// Settings of one attempt (Algorithm 1).
struct PatrolAttemptOptions {
  double step_seconds = 2.0;        ///< mission seconds per step (section 7.2: "Timesteps are two seconds long")
  std::int32_t observe_steps = 90;  ///< observation time, in steps (180 s)
  std::int32_t limit_steps = 600;   ///< the time limit from the start of observation (20 min)
  std::int32_t horizon = 60;        ///< steps of the time-extended MDP
  std::int32_t rollouts = 1;        ///< projections averaged by the forecast (1: the dissertation's single one)
  /// Mission seconds per measured second of computing: 1 charges the host's own time, a larger
  /// factor the time a slower target would take.
  double cpu_scale = 1.0;
  /// The Random baseline: no learning and no forecast; wait a uniform number of steps in
  /// [0, horizon) after the observation and walk the shortest path.
  bool random_start = false;
  PatrolStartRule start_rule = PatrolStartRule::kBestValue;
  PatrolPlanOptions plan{};
  [[nodiscard]] Status Validate() const {
    IRL_RETURN_IF_ERROR(plan.Validate());
    return IsFinite(step_seconds) && step_seconds > 0.0 && observe_steps >= 1 && limit_steps > observe_steps &&
                   horizon >= 1 && rollouts >= 1 && IsFinite(cpu_scale) && cpu_scale > 0.0
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// What the learner of an attempt returns: each agent's weights, and how to predict them.
struct PatrolLearned {
  std::span<double> weights{};         ///< N x F, agent by agent; zero on entry
  std::span<std::int32_t> profile{};   ///< N: each agent's strategy at interactions
  bool interactions = false;           ///< whether the prediction models interactions (mIRL* does not)
  /// Optional mixture: `equilibria` profiles in `profiles` (E x N, room for the workspace's
  /// capacity) with weights `omega`; when equilibria > 0 each projection draws one by omega.
  std::span<std::int32_t> profiles{};
  std::span<double> omega{};
  std::int32_t equilibria = 0;
};

/// The observer's working memory for N patrollers on `map` with `options`' horizon.
struct PatrolObserverWorkspace {
  std::int32_t agents = 0;
  std::span<double> weights{};
  std::span<std::int32_t> profile{};
  std::span<double> reward{};       ///< S A
  std::span<double> values{};       ///< S
  std::span<std::int32_t> greedy{};  ///< S
  std::span<double> stochastic{};   ///< N S A: each agent's predicted (optimal) policy
  std::span<SamplingWorkspace> samplers{};
  ValueIterationWorkspace value_iteration{};
  std::span<std::uint32_t> seen{};
  std::span<double> plan_values{};
  std::span<std::int8_t> plan_moves{};
  std::span<double> plan_leave{};
  std::span<std::int8_t> plan_leave_moves{};
  std::span<std::uint8_t> visible{};
  std::span<std::int32_t> profiles{};        ///< E x N: a learned mixture's profiles
  std::span<double> omega{};                 ///< E
  std::span<std::uint32_t> omega_thresholds{};  ///< E, quantised

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, std::int32_t agents, const PatrolTaskMap& map,
                                                   std::int32_t horizon, std::int32_t equilibria = 0) {
    const auto e = static_cast<std::size_t>(equilibria > 0 ? equilibria : 0);
    const auto n = static_cast<std::size_t>(agents > 0 ? agents : 0);
    const auto cells = static_cast<std::size_t>(map.cells);
    const auto h = static_cast<std::size_t>(horizon > 0 ? horizon : 0);
    const auto states = static_cast<std::size_t>(z.states);
    return ArenaBytes<double>(n * static_cast<std::size_t>(z.features)) + ArenaBytes<std::int32_t>(n) +
           ArenaBytes<double>(z.rows()) + ArenaBytes<double>(states) + ArenaBytes<std::int32_t>(states) +
           ArenaBytes<double>(n * z.rows()) + ArenaBytes<SamplingWorkspace>(n) + n * SamplingWorkspace::Bytes(z) +
           ValueIterationWorkspace::Bytes(z.states) + ArenaBytes<std::uint32_t>((h + 1) * cells) +
           ArenaBytes<double>((h + 1) * cells) + ArenaBytes<std::int8_t>(h * cells) + ArenaBytes<double>(h) +
           ArenaBytes<std::int8_t>(h) +
           ArenaBytes<std::uint8_t>(states) + ArenaBytes<std::int32_t>(e * n) + ArenaBytes<double>(e) +
           ArenaBytes<std::uint32_t>(e);
  }
  /// Carves the workspace for `n` agents, a forecast over `horizon` steps and a mixture of at
  /// most `equilibria` profiles (0: none).
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, std::int32_t n, const PatrolTaskMap& map,
                              std::int32_t horizon, std::int32_t equilibria = 0) {
    if (n < 1 || n > kMaxAgents || horizon < 1 || equilibria < 0) return Status::kInvalidArgument;
    const auto e = static_cast<std::size_t>(equilibria);
    const auto width = static_cast<std::size_t>(n);
    const auto cells = static_cast<std::size_t>(map.cells);
    const auto h = static_cast<std::size_t>(horizon);
    const auto states = static_cast<std::size_t>(z.states);
    agents = n;
    weights = arena.Allocate<double>(width * static_cast<std::size_t>(z.features));
    profile = arena.Allocate<std::int32_t>(width);
    reward = arena.Allocate<double>(z.rows());
    values = arena.Allocate<double>(states);
    greedy = arena.Allocate<std::int32_t>(states);
    stochastic = arena.Allocate<double>(width * z.rows());
    samplers = arena.Allocate<SamplingWorkspace>(width);
    for (SamplingWorkspace& s : samplers) IRL_RETURN_IF_ERROR(s.Create(arena, z));
    IRL_RETURN_IF_ERROR(value_iteration.Create(arena, z.states));
    seen = arena.Allocate<std::uint32_t>((h + 1) * cells);
    plan_values = arena.Allocate<double>((h + 1) * cells);
    plan_moves = arena.Allocate<std::int8_t>(h * cells);
    plan_leave = arena.Allocate<double>(h);
    plan_leave_moves = arena.Allocate<std::int8_t>(h);
    visible = arena.Allocate<std::uint8_t>(states);
    profiles = arena.Allocate<std::int32_t>(e * width);
    omega = arena.Allocate<double>(e);
    omega_thresholds = arena.Allocate<std::uint32_t>(e);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

/// The observer's prediction of each patroller from the learned weights in w.weights (agent by
/// agent): the optimal policy of its weights on mdps[i] (value iteration with default options),
/// kept in w.stochastic and prepared for sampling in w.samplers[i]. Fails with kInvalidArgument
/// on sizes, or a solver's status. O(N (value iteration)).
[[nodiscard]] inline Status PreparePatrolPredictions(std::span<const MdpView> mdps, PatrolObserverWorkspace& w) {
  const auto width = static_cast<std::size_t>(w.agents);
  if (mdps.size() != width || mdps.empty() || w.samplers.size() != width) return Status::kInvalidArgument;
  const auto features = static_cast<std::size_t>(mdps[0].num_features());
  const std::size_t rows = w.reward.size();
  if (w.weights.size() != width * features || w.stochastic.size() != width * rows) return Status::kInvalidArgument;
  for (std::size_t i = 0; i < width; ++i) {
    IRL_RETURN_IF_ERROR(ComputeReward(mdps[i], w.weights.subspan(i * features, features), w.reward));
    IRL_RETURN_IF_ERROR(SolveValueIteration(mdps[i], w.reward, {}, w.value_iteration, w.values, w.greedy, nullptr));
    const std::span<double> policy = w.stochastic.subspan(i * rows, rows);
    IRL_RETURN_IF_ERROR(DeterministicToStochastic(mdps[i], w.greedy, policy));
    IRL_RETURN_IF_ERROR(PrepareSampling(mdps[i], policy, {}, w.samplers[i]));
  }
  return Status::kOk;
}

/// One attempt of Algorithm 1 against the patrollers' true run `mission`, with the observer at
/// `observability`:
///  1. it watches steps [0, observe_steps) and turns what it saw into one joint trajectory (in
///     `observed`, cleared first);
///  2. unless options.random_start, it calls learn(observed, visible, deadline_seconds, learned)
///     with the mission seconds left (divided by cpu_scale) as the learner's budget, times it
///     with `seconds()` and charges the time times cpu_scale to the mission; it predicts each
///     agent by the optimal policy of its learned weights (value iteration on `mdps[i]`);
///  3. at the first step after the computing, it forecasts from the last sightings before that
///     step and plans; the planning is charged too; from the step the computing ends it looks for
///     a start by options.start_rule (the earliest step at which leaving has a positive value, or
///     a positive value of the plan's own policy) and, if there is one, waits and walks the plan;
///     otherwise it waits a step (and keeps watching) and forecasts again, until the time limit.
/// Returns kOk with the outcome in `out`; a failing learner is recorded in out.learner_status and
/// the attempt goes on with the weights it left. Fails (kInvalidArgument, kInvalidOptions,
/// kCapacityExceeded) on bad inputs.
template <class Learn, class Clock>
[[nodiscard]] Status RunPatrolAttempt(const PatrolTaskMap& map, const PatrolViewTable& views,
                                      const InteractionModel& model, std::span<const MdpView> mdps,
                                      const PatrolMissionView& mission, double observability,
                                      const PatrolAttemptOptions& options, Learn&& learn, Clock&& seconds, Rng& rng,
                                      PatrolObserverWorkspace& w, TrajectoryStorage& observed, PatrolAttemptOutcome& out) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  if (w.agents != n || mdps.size() != width || mission.agents != n || mdps.empty() ||
      w.weights.size() != width * static_cast<std::size_t>(mdps[0].num_features())) {
    return Status::kInvalidArgument;
  }
  for (const MdpView& m : mdps) {
    if (m.num_states() != kPatrolStates || m.sizes.rows() != w.reward.size()) return Status::kInvalidArgument;
  }
  out = PatrolAttemptOutcome{};
  IRL_RETURN_IF_ERROR(PatrolVisibleStates(map, observability, w.visible));
  observed.Clear();
  const std::int32_t observe = options.observe_steps < mission.steps ? options.observe_steps : mission.steps;
  IRL_RETURN_IF_ERROR(ObservePatrolMission(mission, w.visible, 0, observe, observed));
  double mission_seconds = static_cast<double>(observe) * options.step_seconds;
  const double limit_seconds = static_cast<double>(options.limit_steps) * options.step_seconds;
  const std::int32_t limit = options.limit_steps < mission.steps ? options.limit_steps : mission.steps;
  PatrolForecast forecast{map.cells, options.horizon, 0, w.seen};
  PatrolPlan plan{map.cells, options.horizon, w.plan_values, w.plan_moves, w.plan_leave, w.plan_leave_moves};
  if (forecast.seen.size() != static_cast<std::size_t>(options.horizon + 1) * static_cast<std::size_t>(map.cells)) {
    return Status::kInvalidArgument;
  }
  const auto steps_at = [&](double s) {
    const double k = s / options.step_seconds;
    if (!(k < static_cast<double>(limit))) return limit;  // also NaN
    auto whole = static_cast<std::int32_t>(k);
    if (static_cast<double>(whole) < k) ++whole;
    return whole;
  };

  if (options.random_start) {
    for (std::uint32_t& v : forecast.seen) v = 0;
    forecast.rollouts = 1;
    IRL_RETURN_IF_ERROR(PlanPatrolPenetration(map, forecast, options.plan, plan));
    const auto wait = static_cast<std::int32_t>(rng.UniformBelow(static_cast<std::uint32_t>(options.horizon)));
    ExecutePatrolPlan(map, views, mission, plan, observe + wait, 0, limit, out);
    out.mission_seconds = static_cast<double>(out.end_step) * options.step_seconds;
    return Status::kOk;
  }

  for (double& x : w.weights) x = 0.0;
  for (std::int32_t& k : w.profile) k = 0;
  PatrolLearned learned{w.weights, w.profile, false, w.profiles, w.omega, 0};
  const double budget = (limit_seconds - mission_seconds) / options.cpu_scale;
  const double learn_start = seconds();
  out.learner_status = learn(static_cast<const TrajectoryStorage&>(observed),
                             std::span<const std::uint8_t>(w.visible), budget, learned);
  out.learning_seconds = seconds() - learn_start;
  mission_seconds += out.learning_seconds * options.cpu_scale;
  for (std::size_t i = 0; i < width; ++i) {
    const std::int32_t k = w.profile[i];
    if (learned.interactions && (k < 0 || k >= model.strategies())) return Status::kInvalidArgument;
  }
  IRL_RETURN_IF_ERROR(PreparePatrolPredictions(mdps, w));
  const JointAgents predicted{mdps, w.samplers, w.profile};
  const auto mixture_size = static_cast<std::size_t>(learned.equilibria > 0 ? learned.equilibria : 0);
  if (mixture_size * width > w.profiles.size() || mixture_size > w.omega_thresholds.size()) {
    return Status::kCapacityExceeded;
  }
  if (mixture_size > 0) {
    IRL_RETURN_IF_ERROR(QuantiseWeights(w.omega.first(mixture_size), w.omega_thresholds.first(mixture_size)));
  }
  const std::span<const std::int32_t> mixture_profiles = w.profiles.first(mixture_size * width);
  const std::span<const std::uint32_t> mixture_thresholds = w.omega_thresholds.first(mixture_size);
  PatrolSighting sightings[kMaxAgents];
  while (true) {
    const std::int32_t now = steps_at(mission_seconds);
    if (now >= limit) {
      out.timed_out = true;
      out.end_step = limit;
      out.mission_seconds = static_cast<double>(limit) * options.step_seconds;
      return Status::kOk;
    }
    if (out.first_forecast_step < 0) out.first_forecast_step = now;
    for (std::int32_t i = 0; i < n; ++i) sightings[i] = LastPatrolSighting(mission, w.visible, i, now);
    const double plan_start = seconds();
    IRL_RETURN_IF_ERROR(ForecastPatrol(model, predicted, learned.interactions, views,
                                       std::span<const PatrolSighting>(sightings, width), now, options.rollouts, rng,
                                       forecast, mixture_profiles, mixture_thresholds));
    IRL_RETURN_IF_ERROR(PlanPatrolPenetration(map, forecast, options.plan, plan));
    const double planning = seconds() - plan_start;
    out.planning_seconds += planning;
    ++out.plans;
    mission_seconds += planning * options.cpu_scale;
    const std::int32_t k0 = steps_at(mission_seconds) - now;
    std::int32_t depart = -1;
    if (options.start_rule == PatrolStartRule::kEarliestPositive) {
      for (std::int32_t k = k0 > 0 ? k0 : 0; k < options.horizon && depart < 0; ++k) {
        if (plan.leave[static_cast<std::size_t>(k)] > 0.0) depart = k;
      }
    }
    const bool found = options.start_rule == PatrolStartRule::kEarliestPositive
                           ? depart >= 0
                           : k0 < options.horizon && plan.Value(k0, map.start) > 0.0;
    if (found) {
      ExecutePatrolPlan(map, views, mission, plan, now, k0, limit, out, depart);
      out.mission_seconds = static_cast<double>(out.end_step) * options.step_seconds;
      return Status::kOk;
    }
    const double next = static_cast<double>(now + 1) * options.step_seconds;
    mission_seconds = mission_seconds > next ? mission_seconds : next;
  }
}

}  // namespace irl
