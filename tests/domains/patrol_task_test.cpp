// The patrol penetration task on the small map: the compiled layout, the detection rule, the
// simulator, the forecast, the time-extended plan and one attempt of Algorithm 1.
#include "irl/domains/patrol_task.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "irl/irl.hpp"

namespace irl {
namespace {

const PatrolTaskMap& Map() { return kPatrolSmallTask; }

std::int32_t Hall(std::int32_t hallway_cell) { return Map().of_hallway[static_cast<std::size_t>(hallway_cell)]; }

/// The observer cells of a set, ascending.
std::vector<std::int32_t> Cells(const PatrolCellSet& set) {
  std::vector<std::int32_t> cells;
  for (std::int32_t c = 0; c < Map().cells; ++c) {
    if (set.Contains(c)) cells.push_back(c);
  }
  return cells;
}

TEST(PatrolTaskMap, TheSmallLayoutIsThePatrolHallwayWithFiveRooms) {
  const PatrolTaskMap& map = Map();
  ASSERT_EQ(map.status, Status::kOk);
  EXPECT_EQ(map.cells, kPatrolCells + 5);
  EXPECT_EQ(map.at[static_cast<std::size_t>(map.start)], (PatrolCell{-7, 9}));
  EXPECT_EQ(map.at[static_cast<std::size_t>(map.goal)], (PatrolCell{1, 0}));
  for (std::int32_t h = 0; h < kPatrolCells; ++h) {
    const std::int32_t c = Hall(h);
    ASSERT_NE(c, kHidden);
    EXPECT_EQ(map.at[static_cast<std::size_t>(c)], kPatrolMap[static_cast<std::size_t>(h)]);
    EXPECT_EQ(map.hallway[static_cast<std::size_t>(c)], h);
    // The hallway's own neighbours are neighbours in the observer's space too.
    if (h + 1 < kPatrolCells) {
      bool adjacent = false;
      for (std::int32_t m = 1; m < kPatrolObserverMoves; ++m) adjacent = adjacent || map.Move(c, m) == Hall(h + 1);
      EXPECT_TRUE(adjacent) << "hallway cells " << h << " and " << h + 1;
    }
  }
  // From the vantage north of cell 0 the hallway is seen in its own order.
  for (std::int32_t k = 0; k < kPatrolCells; ++k) EXPECT_EQ(map.view_order[static_cast<std::size_t>(k)], k);
  // The start's only way out is cell 0; the goal's only way in is the centre cell 15.
  EXPECT_EQ(map.Move(map.start, 3), Hall(0));
  EXPECT_EQ(map.Move(map.start, 1), kHidden);
  EXPECT_EQ(map.Move(map.goal, 4), Hall(kPatrolCentreCell));
  EXPECT_EQ(map.Move(map.goal, 1), kHidden);
}

TEST(PatrolTaskMap, BadLayoutsAreRefused) {
  const auto compile = [](std::array<const char*, 19> rows) {
    return CompilePatrolLayout(rows, kPatrolSmallLayoutOrigin, 6).status;
  };
  std::array<const char*, 19> rows = kPatrolSmallLayout;
  EXPECT_EQ(compile(rows), Status::kOk);
  rows[0] = "#S###S###########";  // two starts
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  rows = kPatrolSmallLayout;
  rows[0] = "#o###o###########";  // no start
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  rows = kPatrolSmallLayout;
  rows[9] = "########.o#######";  // no goal
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  rows = kPatrolSmallLayout;
  rows[3] = "########?########";  // an unknown character
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  rows = kPatrolSmallLayout;
  rows[3] = "#################";  // a hallway cell missing
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  rows = kPatrolSmallLayout;
  rows[3] = "#######..########";  // a hallway cell that is not on the patrol map
  EXPECT_EQ(compile(rows), Status::kInvalidArgument);
  EXPECT_EQ(CompilePatrolLayout(kPatrolSmallLayout, kPatrolSmallLayoutOrigin, -1).status, Status::kInvalidArgument);
}

TEST(PatrolSeenCells, APatrollerSeesAheadAlongItsRowOrColumnUntilAWall) {
  const PatrolTaskMap& map = Map();
  // At the centre facing north: the centre and the six cells above it (cells 14 down to 9).
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(15, PatrolHeading::kNorth))),
            (std::vector<std::int32_t>{Hall(9), Hall(10), Hall(11), Hall(12), Hall(13), Hall(14), Hall(15)}));
  // At the centre facing east: the goal room, then a wall.
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(15, PatrolHeading::kEast))),
            (std::vector<std::int32_t>{Hall(15), map.goal}));
  // At cell 11 facing west: the alcove beside it, then a wall.
  const std::int32_t alcove = map.CellAt(PatrolCell{-1, 4});
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(11, PatrolHeading::kWest))),
            (std::vector<std::int32_t>{alcove, Hall(11)}));
  // Facing a wall: only its own cell.
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(3, PatrolHeading::kNorth))), (std::vector<std::int32_t>{Hall(3)}));
  // The corner cell 7 facing west: cells 1 to 6, six cells, not cell 0 at distance 7.
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(7, PatrolHeading::kWest))),
            (std::vector<std::int32_t>{Hall(1), Hall(2), Hall(3), Hall(4), Hall(5), Hall(6), Hall(7)}));
  // Nothing round a corner: cell 8 facing north sees cell 7 and the wall behind it.
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(8, PatrolHeading::kNorth))), (std::vector<std::int32_t>{Hall(7), Hall(8)}));
  // Walls block sight: an alcove in line with a patroller but behind a wall is not seen.
  EXPECT_FALSE(PatrolSeenCells(map, PatrolState(6, PatrolHeading::kSouth)).Contains(alcove));
  EXPECT_FALSE(PatrolSeenCells(map, PatrolState(24, PatrolHeading::kNorth)).Contains(map.CellAt(PatrolCell{1, -4})));
  EXPECT_EQ(Cells(PatrolSeenCells(map, PatrolState(24, PatrolHeading::kNorth))), (std::vector<std::int32_t>{Hall(24)}));
  // Only the start's column from cell 0: the start is seen, which the judge forgives.
  EXPECT_TRUE(PatrolSeenCells(map, PatrolState(0, PatrolHeading::kNorth)).Contains(map.start));
  const PatrolViewTable views(map);
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    EXPECT_EQ(Cells(views.seen[static_cast<std::size_t>(s)]), Cells(PatrolSeenCells(map, s)));
  }
}

TEST(PatrolVisibleStates, ObservabilityIsTheShareOfTheHallwaySeenFromTheVantage) {
  std::vector<std::uint8_t> visible(kPatrolStates);
  ASSERT_EQ(PatrolVisibleStates(Map(), 0.5, visible), Status::kOk);
  std::int32_t count = 0;
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    count += visible[static_cast<std::size_t>(s)];
    EXPECT_EQ(visible[static_cast<std::size_t>(s)], PatrolCellOf(s) < 16 ? 1 : 0) << s;
  }
  EXPECT_EQ(count, 16 * kPatrolHeadings);
  ASSERT_EQ(PatrolVisibleStates(Map(), 0.0, visible), Status::kOk);
  for (const std::uint8_t v : visible) EXPECT_EQ(v, 0);
  ASSERT_EQ(PatrolVisibleStates(Map(), 1.0, visible), Status::kOk);
  for (const std::uint8_t v : visible) EXPECT_EQ(v, 1);
  EXPECT_EQ(PatrolVisibleStates(Map(), 1.5, visible), Status::kInvalidArgument);
  EXPECT_EQ(PatrolVisibleStates(Map(), std::nan(""), visible), Status::kInvalidArgument);
  std::vector<std::uint8_t> short_mask(10);
  EXPECT_EQ(PatrolVisibleStates(Map(), 0.5, short_mask), Status::kInvalidArgument);
}

/// A forecast and a plan over `horizon` steps in vectors.
struct Planning {
  explicit Planning(std::int32_t horizon)
      : seen(static_cast<std::size_t>(horizon + 1) * static_cast<std::size_t>(Map().cells)),
        values(seen.size()),
        moves(static_cast<std::size_t>(horizon) * static_cast<std::size_t>(Map().cells)),
        leave(static_cast<std::size_t>(horizon)),
        leave_moves(static_cast<std::size_t>(horizon)),
        forecast{Map().cells, horizon, 1, seen},
        plan{Map().cells, horizon, values, moves, leave, leave_moves} {}
  void See(std::int32_t k, std::int32_t cell, std::uint32_t count = 1) {
    seen[static_cast<std::size_t>(k) * static_cast<std::size_t>(Map().cells) + static_cast<std::size_t>(cell)] = count;
  }
  std::vector<std::uint32_t> seen;
  std::vector<double> values;
  std::vector<std::int8_t> moves;
  std::vector<double> leave;
  std::vector<std::int8_t> leave_moves;
  PatrolForecast forecast;
  PatrolPlan plan;
};

/// The plan step at which the plan first leaves the start, or -1.
std::int32_t Departure(const PatrolPlan& plan) {
  for (std::int32_t k = 0; k < plan.horizon; ++k) {
    if (plan.Move(k, Map().start) != 0) return k;
  }
  return -1;
}

/// 17 moves from the start to the goal: the start to cell 0, cells 0 to 15, the goal.
constexpr std::int32_t kShortestPath = 17;

TEST(PlanPatrolPenetration, WithNothingSeenItWalksTheShortestPathAtOnce) {
  Planning p(60);
  const PatrolPlanOptions options;
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kOk);
  EXPECT_NEAR(p.plan.Value(0, Map().start), 10.0 * std::pow(options.discount, kShortestPath - 1), 1e-12);
  EXPECT_EQ(Departure(p.plan), 0);
  // Following the moves reaches the goal in 17 steps.
  std::int32_t c = Map().start;
  std::int32_t k = 0;
  while (c != Map().goal && k < 60) c = Map().Move(c, p.plan.Move(k++, c));
  EXPECT_EQ(c, Map().goal);
  EXPECT_EQ(k, kShortestPath);
  // A horizon shorter than the path leaves nothing to gain.
  Planning q(kShortestPath - 1);
  ASSERT_EQ(PlanPatrolPenetration(Map(), q.forecast, options, q.plan), Status::kOk);
  EXPECT_EQ(q.plan.Value(0, Map().start), 0.0);
}

TEST(PlanPatrolPenetration, ItWaitsAtTheStartUntilTheWayIsClear) {
  Planning p(60);
  for (std::int32_t k = 0; k <= 10; ++k) p.See(k, Hall(0));  // cell 0 watched until step 10
  const PatrolPlanOptions options;
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kOk);
  EXPECT_EQ(Departure(p.plan), 10);  // enters cell 0 at step 11, the first step it is not seen
  EXPECT_NEAR(p.plan.Value(0, Map().start), 10.0 * std::pow(options.discount, 10 + kShortestPath - 1), 1e-12);
  // Leaving earlier walks into the watched cell; from step 10 on, leaving is worth the walk.
  for (std::int32_t k = 0; k < 10; ++k) EXPECT_LT(p.leave[static_cast<std::size_t>(k)], 0.0) << k;
  EXPECT_NEAR(p.leave[10], 10.0 * std::pow(options.discount, kShortestPath - 1), 1e-12);
  EXPECT_EQ(p.leave_moves[10], 3);  // south, into cell 0
  // Watched for the whole horizon, the only way out is closed: no plan with positive value.
  Planning closed(60);
  for (std::int32_t k = 0; k <= 60; ++k) closed.See(k, Hall(0));
  ASSERT_EQ(PlanPatrolPenetration(Map(), closed.forecast, options, closed.plan), Status::kOk);
  EXPECT_EQ(closed.plan.Value(0, Map().start), 0.0);
  EXPECT_EQ(Departure(closed.plan), -1);
}

TEST(PlanPatrolPenetration, ItHidesInAnAlcoveWhileAPatrollerPasses) {
  // Cells 11 to 15 watched at steps 13 to 30 (a patroller ahead) and cells 0 to 10 at steps 15
  // to 40 (one behind): waiting at the start would mean leaving after step 40, but the alcove
  // west of cell 11 is never watched, so the observer leaves at once (cell 11 at step 12, the
  // last before it is watched) and waits there.
  Planning p(80);
  for (std::int32_t k = 13; k <= 30; ++k) {
    for (std::int32_t h = 11; h <= 15; ++h) p.See(k, Hall(h));
  }
  for (std::int32_t k = 15; k <= 40; ++k) {
    for (std::int32_t h = 0; h <= 10; ++h) p.See(k, Hall(h));
  }
  const PatrolPlanOptions options;
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kOk);
  const std::int32_t alcove = Map().CellAt(PatrolCell{-1, 4});
  std::int32_t c = Map().start;
  bool hid = false;
  std::int32_t k = 0;
  for (; k < 80 && c != Map().goal; ++k) {
    c = Map().Move(c, p.plan.Move(k, c));
    hid = hid || c == alcove;
    if (c != Map().start) {
      EXPECT_EQ(p.forecast.Probability(k + 1, c), 0.0) << "step " << k + 1;
    }
  }
  EXPECT_EQ(c, Map().goal);
  EXPECT_TRUE(hid);
  EXPECT_EQ(Departure(p.plan), 0);
  // Out of the alcove into cell 11 at step 31 at the earliest, then 5 moves to the goal.
  EXPECT_EQ(k, 36);
  EXPECT_NEAR(p.plan.Value(0, Map().start), 10.0 * std::pow(options.discount, 35), 1e-12);
}

TEST(PlanPatrolPenetration, ARiskOnThePathIsWeighedByItsProbability) {
  Planning p(60);
  p.forecast.rollouts = 10;
  for (std::int32_t k = 0; k <= 60; ++k) p.See(k, Hall(5), 3);  // cell 5 seen in 3 of 10 projections
  const PatrolPlanOptions options;
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kOk);
  // Moves 1..17; the 6th enters cell 5, 11 moves before the goal: V = g^5 (0.3 (-10) + 0.7 g^11 10).
  const double g = options.discount;
  EXPECT_NEAR(p.plan.Value(0, Map().start), std::pow(g, 5) * (0.3 * -10.0 + 0.7 * std::pow(g, 11) * 10.0), 1e-12);
  // Seen in 6 of 10, the expected return is negative and the observer stays.
  for (std::int32_t k = 0; k <= 60; ++k) p.See(k, Hall(5), 6);
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kOk);
  EXPECT_EQ(p.plan.Value(0, Map().start), 0.0);
}

TEST(PlanPatrolPenetration, BadSizesAndOptionsAreRefused) {
  Planning p(10);
  PatrolPlanOptions options;
  options.discount = 0.0;
  EXPECT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kInvalidOptions);
  options = PatrolPlanOptions{};
  options.detection_reward = 1.0;
  EXPECT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kInvalidOptions);
  options = PatrolPlanOptions{};
  p.plan.value = std::span<double>(p.values).first(5);
  EXPECT_EQ(PlanPatrolPenetration(Map(), p.forecast, options, p.plan), Status::kInvalidArgument);
}

/// The patrol MDP with its optimal policy prepared for sampling, for `agents` patrollers.
struct Patrollers {
  explicit Patrollers(double success = 0.925, std::int32_t agents = 2) : mdps(static_cast<std::size_t>(agents)) {
    PatrolOptions options;
    options.success_probability = success;
    EXPECT_EQ(BuildPatrolMdp(options, *storage), Status::kOk);
    const MdpView mdp = storage->view();
    for (MdpView& m : mdps) m = mdp;
    std::vector<double> reward(mdp.sizes.rows()), values(kPatrolStates);
    std::vector<std::int32_t> optimal(kPatrolStates);
    EXPECT_EQ(ComputeReward(mdp, options.true_weights, reward), Status::kOk);
    ValueIterationWorkspace vi;
    EXPECT_EQ(vi.Create(arena, kPatrolStates), Status::kOk);
    EXPECT_EQ(SolveValueIteration(mdp, reward, {}, vi, values, optimal, nullptr), Status::kOk);
    policy.resize(mdp.sizes.rows());
    EXPECT_EQ(DeterministicToStochastic(mdp, optimal, policy), Status::kOk);
    samplers.resize(static_cast<std::size_t>(agents));
    for (SamplingWorkspace& s : samplers) {
      EXPECT_EQ(s.Create(arena, mdp.sizes), Status::kOk);
      EXPECT_EQ(PrepareSampling(mdp, policy, {}, s), Status::kOk);
    }
    profile.assign(static_cast<std::size_t>(agents), PatrolInteraction::kSidestep);
    if (agents > 1) profile[1] = PatrolInteraction::kStop;
  }
  [[nodiscard]] JointAgents agents() const { return JointAgents{mdps, samplers, profile}; }
  std::unique_ptr<PatrolMdp> storage = std::make_unique<PatrolMdp>();
  std::vector<std::byte> memory = std::vector<std::byte>(1 << 20);
  Arena arena{memory};
  std::vector<MdpView> mdps;
  std::vector<double> policy;
  std::vector<SamplingWorkspace> samplers;
  std::vector<std::int32_t> profile;
};

/// A mission's storage.
struct Mission {
  Mission(std::int32_t agents, std::int32_t steps)
      : states(static_cast<std::size_t>(agents * steps)), actions(states.size()), view{agents, steps, states, actions} {}
  std::vector<std::int32_t> states;
  std::vector<std::int32_t> actions;
  PatrolMissionView view;
};

TEST(ForecastPatrol, OnDeterministicMovesOneProjectionFromTheLastSightingIsTheTruth) {
  // One patroller whose moves always succeed: projected from where it was last seen, it is
  // where the simulator put it at every later step, so the forecast is the truth's view.
  const Patrollers patroller(1.0, 1);
  const PatrolInteraction game;
  const InteractionModel model = game.model(1);
  Mission mission(1, 200);
  Rng rng(11);
  ASSERT_EQ(SimulatePatrolMission(model, patroller.agents(), 40, rng, mission.view), Status::kOk);
  std::vector<std::uint8_t> visible(kPatrolStates);
  ASSERT_EQ(PatrolVisibleStates(Map(), 0.3, visible), Status::kOk);
  const std::int32_t now = 120;
  const PatrolSighting seen = LastPatrolSighting(mission.view, visible, 0, now);
  ASSERT_GE(seen.step, 0);
  ASSERT_LT(seen.step, now);
  EXPECT_EQ(seen.state, mission.view.State(0, seen.step));
  EXPECT_NE(visible[static_cast<std::size_t>(mission.view.State(0, seen.step))], 0);
  for (std::int32_t t = seen.step + 1; t < now; ++t) EXPECT_EQ(visible[static_cast<std::size_t>(mission.view.State(0, t))], 0);
  const PatrolViewTable views(Map());
  Planning p(60);
  std::vector<std::int32_t> positions(61, -7);
  p.forecast.positions = positions;
  ASSERT_EQ(ForecastPatrol(model, patroller.agents(), false, views, std::span<const PatrolSighting>(&seen, 1), now, 1, rng,
                           p.forecast),
            Status::kOk);
  for (std::int32_t k = 0; k <= 60; ++k) {
    // The recorded projection is the patroller's true path.
    ASSERT_EQ(positions[static_cast<std::size_t>(k)], mission.view.State(0, now + k)) << "step " << now + k;
    const PatrolCellSet& truth = views.seen[static_cast<std::size_t>(mission.view.State(0, now + k))];
    for (std::int32_t c = 0; c < Map().cells; ++c) {
      ASSERT_EQ(p.forecast.Probability(k, c), truth.Contains(c) ? 1.0 : 0.0) << "step " << now + k << " cell " << c;
    }
  }
  // What the observer saw tells the same last sightings as the mission seen through `visible`.
  auto observed = std::make_unique<FixedTrajectories<1, 200>>();
  ASSERT_EQ(ObservePatrolMission(mission.view, visible, 0, 200, *observed), Status::kOk);
  for (const std::int32_t before : {0, 1, seen.step, seen.step + 1, now, 199, 200, 500}) {
    const PatrolSighting a = LastPatrolSighting(mission.view, visible, 0, before);
    const PatrolSighting b = LastPatrolSighting(*observed, 0, before);
    EXPECT_EQ(a.step, b.step) << before;
    EXPECT_EQ(a.state, b.state) << before;
  }
  EXPECT_EQ(LastPatrolSighting(*observed, 0, now).step, seen.step);
  EXPECT_EQ(LastPatrolSighting(*observed, 1, now).step, -1);  // no such part
  // Room for positions of another length is refused, as is a sighting at or after `now`.
  std::vector<std::int32_t> short_positions(60);
  p.forecast.positions = short_positions;
  EXPECT_EQ(ForecastPatrol(model, patroller.agents(), false, views, std::span<const PatrolSighting>(&seen, 1), now, 1, rng,
                           p.forecast),
            Status::kInvalidArgument);
  p.forecast.positions = {};
  const PatrolSighting late{now, seen.state};
  EXPECT_EQ(ForecastPatrol(model, patroller.agents(), false, views, std::span<const PatrolSighting>(&late, 1), now, 1, rng,
                           p.forecast),
            Status::kInvalidArgument);
}

TEST(ForecastPatrol, ManyProjectionsGiveProbabilitiesAndInteractionsChangeThem) {
  const Patrollers patrollers;
  const PatrolInteraction game;
  const InteractionModel model = game.model(2);
  const PatrolViewTable views(Map());
  // Both seen at step 0 facing each other two cells apart in the vertical hallway.
  const std::array<PatrolSighting, 2> seen = {
      {{0, PatrolState(13, PatrolHeading::kSouth)}, {0, PatrolState(17, PatrolHeading::kNorth)}}};
  Planning with(20), without(20), again(20);
  Rng rng_with(3), rng_without(3), rng_again(4);
  ASSERT_EQ(ForecastPatrol(model, patrollers.agents(), true, views, seen, 1, 400, rng_with, with.forecast), Status::kOk);
  ASSERT_EQ(ForecastPatrol(model, patrollers.agents(), false, views, seen, 1, 400, rng_without, without.forecast),
            Status::kOk);
  ASSERT_EQ(ForecastPatrol(model, patrollers.agents(), false, views, seen, 1, 400, rng_again, again.forecast),
            Status::kOk);
  double difference = 0.0;
  double noise = 0.0;
  bool fractional = false;
  for (std::int32_t k = 0; k <= 20; ++k) {
    for (std::int32_t c = 0; c < Map().cells; ++c) {
      const double a = with.forecast.Probability(k, c);
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, 1.0);
      fractional = fractional || (a > 0.05 && a < 0.95);
      difference += std::abs(a - without.forecast.Probability(k, c));
      noise += std::abs(again.forecast.Probability(k, c) - without.forecast.Probability(k, c));
    }
  }
  EXPECT_TRUE(fractional);
  // The meeting (Sidestep against Stop, moves completing with 0.33) slows both down: the
  // forecasts with and without it differ far more than two forecasts without it from two seeds.
  EXPECT_GT(difference, 3.0 * noise) << difference << " against " << noise;
}

/// A mission in which every patroller stands still in `state` for all steps.
Mission StandingPatrol(std::int32_t state, std::int32_t steps = 200) {
  Mission m(1, steps);
  for (std::int32_t t = 0; t < steps; ++t) {
    m.states[static_cast<std::size_t>(t)] = state;
    m.actions[static_cast<std::size_t>(t)] = static_cast<std::int32_t>(PatrolAction::kStop);
  }
  return m;
}

TEST(ExecutePatrolPlan, TheObserverIsForgivenAtItsStartAndJudgedAtTheStepItArrives) {
  const PatrolViewTable views(Map());
  // A patroller in cell 0 facing north (it sees the start) until mission step 34, then gone to
  // the far end of the south section. The forecast says so: cell 0 and the start seen for plan
  // steps 0..14 (mission steps 20..34).
  Mission m = StandingPatrol(PatrolState(30, PatrolHeading::kEast));
  for (std::int32_t t = 0; t < 35; ++t) m.states[static_cast<std::size_t>(t)] = PatrolState(0, PatrolHeading::kNorth);
  Planning p(60);
  for (std::int32_t k = 0; k <= 14; ++k) {
    p.See(k, Hall(0));
    p.See(k, Map().start);
  }
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, PatrolPlanOptions{}, p.plan), Status::kOk);
  EXPECT_GT(p.plan.Value(0, Map().start), 0.0);  // waiting at the seen start costs nothing
  for (const std::int32_t depart : {-1, 14}) {
    PatrolAttemptOutcome out;
    ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 200, out, depart);
    EXPECT_TRUE(out.goal_reached) << depart;
    EXPECT_EQ(out.start_step, 34) << depart;
    EXPECT_EQ(out.end_step, 34 + kShortestPath) << depart;
  }
  // Leaving one step early, the observer enters cell 0 at step 34 while the patroller is there.
  PatrolAttemptOutcome early;
  ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 200, early, 13);
  EXPECT_TRUE(early.detected);
  EXPECT_EQ(early.end_step, 34);
  // The judge looks at the patrollers at the step the observer arrives: a patroller in cell 0
  // (facing the start, so it sees nothing else of the path) one step before or after the
  // observer is there does not see it.
  Planning clear(60);
  ASSERT_EQ(PlanPatrolPenetration(Map(), clear.forecast, PatrolPlanOptions{}, clear.plan), Status::kOk);
  for (const std::int32_t watching : {20, 21, 22}) {
    Mission w = StandingPatrol(PatrolState(30, PatrolHeading::kEast));
    w.states[static_cast<std::size_t>(watching)] = PatrolState(0, PatrolHeading::kNorth);
    PatrolAttemptOutcome out;
    ExecutePatrolPlan(Map(), views, w.view, clear.plan, 20, 0, 200, out);  // in cell 0 at step 21
    EXPECT_EQ(out.detected, watching == 21) << watching;
    EXPECT_EQ(out.goal_reached, watching != 21) << watching;
  }
}

TEST(ExecutePatrolPlan, TheJudgeUsesTheTruePatrollersAndForgivesTheStart) {
  const PatrolViewTable views(Map());
  Planning p(60);  // nothing forecast: the shortest path at once
  ASSERT_EQ(PlanPatrolPenetration(Map(), p.forecast, PatrolPlanOptions{}, p.plan), Status::kOk);
  {
    // A patroller in cell 1 facing west sees cell 0: seen on the first step out.
    const Mission m = StandingPatrol(PatrolState(1, PatrolHeading::kWest));
    PatrolAttemptOutcome out;
    ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 200, out);
    EXPECT_TRUE(out.detected);
    EXPECT_FALSE(out.goal_reached);
    EXPECT_EQ(out.start_step, 20);
    EXPECT_EQ(out.end_step, 21);
  }
  {
    // In cell 0 facing north it sees the start: the observer waiting there is not judged, and
    // entering cell 0 (the patroller's own) is.
    const Mission m = StandingPatrol(PatrolState(0, PatrolHeading::kNorth));
    PatrolAttemptOutcome out;
    ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 200, out);
    EXPECT_TRUE(out.detected);
    EXPECT_EQ(out.end_step, 21);
  }
  {
    // Facing away at the far end of the south section: never seen, the goal after 17 steps.
    const Mission m = StandingPatrol(PatrolState(30, PatrolHeading::kEast));
    PatrolAttemptOutcome out;
    ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 200, out);
    EXPECT_TRUE(out.goal_reached);
    EXPECT_FALSE(out.detected);
    EXPECT_EQ(out.end_step, 20 + kShortestPath);
    ASSERT_EQ(out.path_length, kShortestPath);
    EXPECT_EQ(out.observer_cells[kShortestPath - 1], Map().goal);
    // The same walk with the time limit before the arrival times out.
    PatrolAttemptOutcome late;
    ExecutePatrolPlan(Map(), views, m.view, p.plan, 20, 0, 30, late);
    EXPECT_TRUE(late.timed_out);
    EXPECT_FALSE(late.goal_reached);
    EXPECT_EQ(late.end_step, 30);
  }
}

/// One attempt with a learner that returns the true weights and equilibrium (Known Policy).
struct Attempt {
  Attempt() : mission(2, 601) {
    model = game.model(2);  // a view of `game`, which lives as long as the attempt
    Rng rng(5);
    EXPECT_EQ(SimulatePatrolMission(model, patrollers.agents(), 60, rng, mission.view), Status::kOk);
    EXPECT_EQ(workspace.Create(arena, patrollers.mdps[0].sizes, 2, Map(), 60), Status::kOk);
  }
  Status Run(const PatrolAttemptOptions& options, double step_of_clock, double* budget, PatrolAttemptOutcome& out) {
    double clock = 0.0;
    Rng rng(9);
    return RunPatrolAttempt(
        Map(), views, model, patrollers.mdps, mission.view, 0.5, options,
        [&](const TrajectoryStorage& seen, std::span<const std::uint8_t>, double b, PatrolLearned& learned) {
          *budget = b;
          observed_parts = seen.size();
          for (std::size_t i = 0; i < 2; ++i) {
            for (std::size_t f = 0; f < kPatrolFeatures; ++f) learned.weights[i * kPatrolFeatures + f] = kPatrolTrueWeights[f];
            learned.profile[i] = patrollers.profile[i];
          }
          learned.interactions = true;
          return Status::kOk;
        },
        [&]() { return clock += step_of_clock; }, rng, workspace, observed, out);
  }
  Patrollers patrollers;
  const PatrolInteraction game;
  InteractionModel model;
  Mission mission;
  const PatrolViewTable views{Map()};
  std::vector<std::byte> memory = std::vector<std::byte>(PatrolObserverWorkspace::Bytes(PatrolOptions::sizes(), 2, Map(), 60));
  Arena arena{memory};
  PatrolObserverWorkspace workspace;
  FixedTrajectories<2, 2 * 601> observed;
  std::int32_t observed_parts = 0;
};

TEST(RunPatrolAttempt, ComputingTimeIsChargedToTheMission) {
  Attempt a;
  PatrolAttemptOptions options;
  options.rollouts = 16;
  double budget = 0.0;
  PatrolAttemptOutcome frozen;
  ASSERT_EQ(a.Run(options, 0.0, &budget, frozen), Status::kOk);
  EXPECT_EQ(a.observed_parts, 2);
  EXPECT_DOUBLE_EQ(budget, (600 - 90) * 2.0);
  EXPECT_EQ(frozen.learning_seconds, 0.0);
  EXPECT_GE(frozen.plans, 1);
  EXPECT_TRUE(frozen.goal_reached || frozen.detected || frozen.timed_out);
  EXPECT_EQ(frozen.first_forecast_step, 90);
  EXPECT_GE(frozen.start_step, 90);
  // A clock that advances 25 s at every reading: learning is read twice (25 s), each plan twice.
  PatrolAttemptOutcome charged;
  ASSERT_EQ(a.Run(options, 25.0, &budget, charged), Status::kOk);
  EXPECT_DOUBLE_EQ(charged.learning_seconds, 25.0);
  EXPECT_DOUBLE_EQ(charged.planning_seconds, 25.0 * charged.plans);
  // The first forecast is made at step 103 (180 s + 25 s, rounded up), and its plan is followed
  // from the step its own 25 s end at (step 115): the observer cannot leave before.
  EXPECT_EQ(charged.first_forecast_step, 103);
  EXPECT_TRUE(charged.start_step >= 115 || charged.start_step == -1) << charged.start_step;
  // Scaled to a target four times slower, the learner's budget shrinks and the charge grows.
  options.cpu_scale = 4.0;
  PatrolAttemptOutcome slow;
  ASSERT_EQ(a.Run(options, 10.0, &budget, slow), Status::kOk);
  EXPECT_DOUBLE_EQ(budget, (600 - 90) * 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(slow.learning_seconds, 10.0);
  EXPECT_EQ(slow.first_forecast_step, 90 + 20);
  EXPECT_TRUE(slow.start_step >= 90 + 40 || slow.start_step == -1) << slow.start_step;
  // A plan that takes 100 mission seconds leaves 10 of the horizon's 60 steps, fewer than the
  // 17 the walk needs: no plan is ever followed and the attempt times out.
  PatrolAttemptOutcome late;
  ASSERT_EQ(a.Run(options, 25.0, &budget, late), Status::kOk);
  EXPECT_TRUE(late.timed_out);
  EXPECT_EQ(late.start_step, -1);
  // Computing that outlasts the time limit times out.
  PatrolAttemptOutcome hopeless;
  ASSERT_EQ(a.Run(options, 400.0, &budget, hopeless), Status::kOk);
  EXPECT_TRUE(hopeless.timed_out);
  EXPECT_FALSE(hopeless.goal_reached);
}

TEST(RunPatrolAttempt, BadOptionsAreRefused) {
  Attempt a;
  double budget = 0.0;
  PatrolAttemptOutcome out;
  PatrolAttemptOptions options;
  options.limit_steps = options.observe_steps;
  EXPECT_EQ(a.Run(options, 0.0, &budget, out), Status::kInvalidOptions);
  options = PatrolAttemptOptions{};
  options.cpu_scale = 0.0;
  EXPECT_EQ(a.Run(options, 0.0, &budget, out), Status::kInvalidOptions);
  options = PatrolAttemptOptions{};
  options.horizon = 30;  // the workspace was sized for 60
  EXPECT_EQ(a.Run(options, 0.0, &budget, out), Status::kInvalidArgument);
}

}  // namespace
}  // namespace irl
