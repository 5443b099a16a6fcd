#include "irl/domains/patrol.hpp"
#include "irl/domains/patrol_dynamics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "domain_test_support.hpp"
#include "irl/irl.hpp"

namespace irl {
namespace {

constexpr auto kForward = PatrolAction::kForward;
constexpr auto kLeft = PatrolAction::kLeft;
constexpr auto kRight = PatrolAction::kRight;
constexpr auto kStop = PatrolAction::kStop;
constexpr auto kEast = PatrolHeading::kEast;
constexpr auto kNorth = PatrolHeading::kNorth;
constexpr auto kWest = PatrolHeading::kWest;
constexpr auto kSouth = PatrolHeading::kSouth;

constexpr std::uint8_t kLeftBit = 1;
constexpr std::uint8_t kRightBit = 2;
constexpr std::uint8_t kNavigationBit = 4;
constexpr std::uint8_t kFloorBit = 8;

// The map is data the compiler can read.
static_assert(PatrolCentreDistance(kPatrolGoalCells[0]) == 12 && PatrolCentreDistance(kPatrolGoalCells[1]) == 12);
static_assert(PatrolIntendedNext(PatrolState(kPatrolCentreCell, kNorth), kForward) ==
              PatrolState(kPatrolCentreCell - 1, kNorth));
static_assert(PatrolTransitionFeatureMask(PatrolState(0, kEast), kLeft) ==
              (kRightBit | kNavigationBit | kFloorBit));

std::int32_t S(std::int32_t cell, PatrolHeading heading) { return PatrolState(cell, heading); }
std::int32_t A(PatrolAction action) { return static_cast<std::int32_t>(action); }

// Cell lookup written here from the coordinates, independent of the header's search.
std::map<std::pair<int, int>, std::int32_t> CellsByCoordinate() {
  std::map<std::pair<int, int>, std::int32_t> cells;
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    cells[{kPatrolMap[static_cast<std::size_t>(c)].x, kPatrolMap[static_cast<std::size_t>(c)].y}] = c;
  }
  return cells;
}

using Solved = testing::SolvedDomain<PatrolMdp>;

std::unique_ptr<Solved> SolveDefault() {
  return testing::SolveDomain<PatrolMdp>(PatrolOptions{}, [](const PatrolOptions& o, PatrolMdp& m) { return BuildPatrolMdp(o, m); },
                                      [](const PatrolOptions& o, std::span<double> w) { return PatrolTrueWeights(o, w); }, kPatrolFeatures);
}

TEST(PatrolDomain, BuildsAValid124StateMdp) {
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, storage), Status::kOk);
  const MdpView mdp = storage.view();
  MdpDefect defect;
  EXPECT_EQ(ValidateMdp(mdp, &defect), Status::kOk) << defect.state << " " << defect.action;
  EXPECT_EQ(mdp.num_states(), 124);
  EXPECT_EQ(mdp.num_actions(), 4);
  EXPECT_EQ(mdp.num_features(), 16);
  EXPECT_EQ(mdp.max_successors(), 2);
  EXPECT_DOUBLE_EQ(mdp.discount, 0.95);
  for (std::int32_t s = 0; s < 124; ++s) {
    EXPECT_DOUBLE_EQ(mdp.initial[static_cast<std::size_t>(s)], 1.0 / 124.0);
    for (std::int32_t a = 0; a < 4; ++a) EXPECT_TRUE(mdp.IsApplicable(s, a));
  }
}

/// Both views hold the same numbers in every array.
void ExpectSameModel(const MdpView& a, const MdpView& b) {
  EXPECT_EQ(a.sizes.states, b.sizes.states);
  EXPECT_EQ(a.sizes.actions, b.sizes.actions);
  EXPECT_EQ(a.sizes.successors, b.sizes.successors);
  EXPECT_EQ(a.sizes.features, b.sizes.features);
  EXPECT_EQ(a.discount, b.discount);
  const auto same = [](auto x, auto y) { return std::equal(x.begin(), x.end(), y.begin(), y.end()); };
  EXPECT_TRUE(same(a.next, b.next));
  EXPECT_TRUE(same(a.probability, b.probability));
  EXPECT_TRUE(same(a.successor_count, b.successor_count));
  EXPECT_TRUE(same(a.features, b.features));
  EXPECT_TRUE(same(a.initial, b.initial));
}

// Filled by the compiler: the image's read-only copy of the model.
constexpr PatrolMdpTables kConstantModel = MakePatrolMdpTables(PatrolOptions{});

TEST(PatrolDomain, TheConstantTablesAreTheBuiltMdp) {
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, storage), Status::kOk);
  ExpectSameModel(kConstantModel.view(), storage.view());
  EXPECT_EQ(ValidateMdp(kConstantModel.view()), Status::kOk);
  // Other options too, the corner cases of the success probability included.
  for (const double p : {0.0, 0.7, 1.0}) {
    PatrolOptions options;
    options.success_probability = p;
    options.discount = 0.9;
    ASSERT_EQ(BuildPatrolMdp(options, storage), Status::kOk);
    const auto tables = std::make_unique<PatrolMdpTables>(MakePatrolMdpTables(options));
    ExpectSameModel(tables->view(), storage.view());
  }
}

TEST(PatrolDomain, MapIsOneConnectedHallwayOfThirtyOneCells) {
  const auto cells = CellsByCoordinate();
  EXPECT_EQ(cells.size(), 31U) << "two cells share coordinates";
  // Sections: 8 cells at y = 8, 15 at x = 0 with |y| <= 7, 8 at y = -8.
  int north = 0, vertical = 0, south = 0;
  for (const PatrolCell& c : kPatrolMap) {
    north += c.y == 8 ? 1 : 0;
    vertical += c.x == 0 && c.y >= -7 && c.y <= 7 ? 1 : 0;
    south += c.y == -8 ? 1 : 0;
  }
  EXPECT_EQ(north, 8);
  EXPECT_EQ(vertical, 15);
  EXPECT_EQ(south, 8);
  // Neighbours: exactly the cells one unit away, symmetric, and consecutive in hallway order.
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    int degree = 0;
    for (std::int32_t h = 0; h < 4; ++h) {
      const auto heading = static_cast<PatrolHeading>(h);
      const PatrolCell at = kPatrolMap[static_cast<std::size_t>(c)];
      const PatrolCell step = PatrolHeadingStep(heading);
      const auto found = cells.find({at.x + step.x, at.y + step.y});
      const std::int32_t expected = found == cells.end() ? kHidden : found->second;
      const std::int32_t n = PatrolNeighbour(c, heading);
      EXPECT_EQ(n, expected) << "cell " << c << " heading " << h;
      if (n == kHidden) continue;
      ++degree;
      EXPECT_EQ(n == c + 1 || n == c - 1, true) << c << " -> " << n;
      EXPECT_EQ(PatrolNeighbour(n, static_cast<PatrolHeading>((h + 2) % 4)), c);
    }
    EXPECT_EQ(degree, c == 0 || c == kPatrolCells - 1 ? 1 : 2) << "cell " << c;
  }
  // Breadth-first search from one end reaches every cell.
  std::vector<bool> seen(31, false);
  std::vector<std::int32_t> queue = {0};
  seen[0] = true;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (std::int32_t h = 0; h < 4; ++h) {
      const std::int32_t n = PatrolNeighbour(queue[i], static_cast<PatrolHeading>(h));
      if (n != kHidden && !seen[static_cast<std::size_t>(n)]) {
        seen[static_cast<std::size_t>(n)] = true;
        queue.push_back(n);
      }
    }
  }
  EXPECT_EQ(queue.size(), 31U);
  EXPECT_EQ(PatrolNeighbour(-1, kEast), kHidden);
  EXPECT_EQ(PatrolNeighbour(31, kEast), kHidden);
  EXPECT_EQ(PatrolCellAt({1, 1}), kHidden);
}

TEST(PatrolDomain, ManhattanDistanceFromTheCentreIsTheWalkingDistance) {
  EXPECT_EQ(kPatrolMap[static_cast<std::size_t>(kPatrolCentreCell)], (PatrolCell{0, 0}));
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    EXPECT_EQ(PatrolCentreDistance(c), c > 15 ? c - 15 : 15 - c) << "cell " << c;
  }
  EXPECT_EQ(PatrolCentreDistance(kPatrolEndCells[0]), 15);
  EXPECT_EQ(PatrolCentreDistance(kPatrolEndCells[1]), 15);
  // The goal cells are the 5th of each horizontal section counted from its corner (A.1.3).
  EXPECT_EQ(kPatrolMap[3], (PatrolCell{-4, 8}));
  EXPECT_EQ(kPatrolMap[27], (PatrolCell{4, -8}));
  EXPECT_EQ(PatrolCentreDistance(-1), -1);
  const auto to = [](std::int32_t cell) { return PatrolHeadingToCentre(cell); };
  EXPECT_EQ(to(3), static_cast<std::int32_t>(kEast));
  EXPECT_EQ(to(7), static_cast<std::int32_t>(kSouth));   // north corner
  EXPECT_EQ(to(10), static_cast<std::int32_t>(kSouth));
  EXPECT_EQ(to(20), static_cast<std::int32_t>(kNorth));
  EXPECT_EQ(to(23), static_cast<std::int32_t>(kNorth));  // south corner
  EXPECT_EQ(to(27), static_cast<std::int32_t>(kWest));
  EXPECT_EQ(to(kPatrolCentreCell), kHidden);
}

TEST(PatrolDomain, NumbersStatesAsCellTimesFourPlusHeading) {
  EXPECT_EQ(S(0, kEast), 0);
  EXPECT_EQ(S(0, kSouth), 3);
  EXPECT_EQ(S(15, kNorth), 61);
  EXPECT_EQ(S(30, kSouth), 123);
  EXPECT_EQ(S(31, kEast), kHidden);
  EXPECT_EQ(S(-1, kEast), kHidden);
  for (std::int32_t s = 0; s < kPatrolStates; ++s) EXPECT_EQ(S(PatrolCellOf(s), PatrolHeadingOf(s)), s);
  EXPECT_EQ(PatrolCellOf(124), kHidden);
  EXPECT_EQ(PatrolCellOf(-1), kHidden);
  EXPECT_EQ(PatrolTurnLeft(kEast), kNorth);
  EXPECT_EQ(PatrolTurnLeft(kSouth), kEast);
  EXPECT_EQ(PatrolTurnRight(kEast), kSouth);
  EXPECT_EQ(PatrolTurnRight(kNorth), kEast);
}

TEST(PatrolDomain, TransitionRowsSucceedWithNinetyTwoAndAHalfPercentAndOtherwiseStay) {
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, storage), Status::kOk);
  const MdpView mdp = storage.view();
  // Hand-picked rows.
  EXPECT_DOUBLE_EQ(mdp.Transition(S(15, kNorth), A(kForward), S(14, kNorth)), 0.925);
  EXPECT_NEAR(mdp.Transition(S(15, kNorth), A(kForward), S(15, kNorth)), 0.075, 1e-15);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(7, kNorth), A(kForward), S(7, kNorth)), 1.0);  // wall
  EXPECT_EQ(mdp.SuccessorCount(S(7, kNorth), A(kForward)), 1);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(7, kWest), A(kForward), S(6, kWest)), 0.925);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(0, kWest), A(kForward), S(0, kWest)), 1.0);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(27, kEast), A(kLeft), S(27, kNorth)), 0.925);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(27, kEast), A(kRight), S(27, kSouth)), 0.925);
  EXPECT_DOUBLE_EQ(mdp.Transition(S(27, kEast), A(kStop), S(27, kEast)), 1.0);
  // Every row against the rule computed here from the coordinates.
  const auto cells = CellsByCoordinate();
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    for (std::int32_t h = 0; h < 4; ++h) {
      const std::int32_t s = c * 4 + h;
      const PatrolCell at = kPatrolMap[static_cast<std::size_t>(c)];
      const int dx[4] = {1, 0, -1, 0};
      const int dy[4] = {0, 1, 0, -1};
      const auto ahead = cells.find({at.x + dx[h], at.y + dy[h]});
      const std::int32_t intended[4] = {ahead == cells.end() ? s : ahead->second * 4 + h,
                                        c * 4 + (h + 1) % 4, c * 4 + (h + 3) % 4, s};
      for (std::int32_t a = 0; a < 4; ++a) {
        std::vector<double> expected(124, 0.0);
        expected[static_cast<std::size_t>(intended[a])] += 0.925;
        expected[static_cast<std::size_t>(s)] += 0.075;
        EXPECT_EQ(mdp.SuccessorCount(s, a), intended[a] == s ? 1 : 2) << "s=" << s << " a=" << a;
        for (std::int32_t n = 0; n < 124; ++n) {
          EXPECT_NEAR(mdp.Transition(s, a, n), expected[static_cast<std::size_t>(n)], 1e-15)
              << "s=" << s << " a=" << a << " n=" << n;
        }
        EXPECT_EQ(PatrolIntendedNext(s, static_cast<PatrolAction>(a)), intended[a]);
      }
    }
  }
}

TEST(PatrolDomain, SuccessProbabilityIsAnOption) {
  PatrolOptions options;
  options.success_probability = 0.7;
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(options, storage), Status::kOk);
  EXPECT_EQ(ValidateMdp(storage.view()), Status::kOk);
  EXPECT_DOUBLE_EQ(storage.view().Transition(S(10, kSouth), A(kForward), S(11, kSouth)), 0.7);
  EXPECT_NEAR(storage.view().Transition(S(10, kSouth), A(kForward), S(10, kSouth)), 0.3, 1e-15);
  options.success_probability = 1.0;
  ASSERT_EQ(BuildPatrolMdp(options, storage), Status::kOk);
  EXPECT_EQ(ValidateMdp(storage.view()), Status::kOk);
  EXPECT_EQ(storage.view().SuccessorCount(S(10, kSouth), A(kForward)), 1);
  EXPECT_DOUBLE_EQ(storage.view().Transition(S(10, kSouth), A(kForward), S(11, kSouth)), 1.0);
}

TEST(PatrolDomain, RewardFeaturesAreOneHotAsAppendixA14ListsThem) {
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, storage), Status::kOk);
  const MdpView mdp = storage.view();
  std::vector<int> per_feature(16, 0);
  for (std::int32_t s = 0; s < 124; ++s) {
    for (std::int32_t a = 0; a < 4; ++a) {
      int ones = 0;
      for (std::int32_t f = 0; f < 16; ++f) {
        const double v = mdp.Feature(s, a, f);
        EXPECT_TRUE(v == 0.0 || v == 1.0);
        if (v == 1.0) {
          ++ones;
          ++per_feature[static_cast<std::size_t>(f)];
          EXPECT_EQ(f, PatrolRewardFeature(s, static_cast<PatrolAction>(a)));
        }
      }
      EXPECT_EQ(ones, 1) << "s=" << s << " a=" << a;
    }
  }
  // 30 hallway links walked both ways; at every distance 1..14 two cells with four turns each
  // towards the centre (two from facing away, one from each side); the rest is the catch-all.
  EXPECT_EQ(per_feature[0], 60);
  for (int x = 1; x <= 14; ++x) EXPECT_EQ(per_feature[static_cast<std::size_t>(x)], 8) << "distance " << x;
  EXPECT_EQ(per_feature[15], 496 - 60 - 14 * 8);
  const auto feature = [](std::int32_t cell, PatrolHeading h, PatrolAction a) {
    return PatrolRewardFeature(S(cell, h), a);
  };
  // The south goal cell, distance 12, where the centre is to the west: a turn-back from east.
  EXPECT_EQ(feature(27, kEast, kLeft), 12);
  EXPECT_EQ(feature(27, kNorth, kLeft), 12);
  EXPECT_EQ(feature(27, kEast, kRight), 12);
  EXPECT_EQ(feature(27, kSouth, kRight), 12);
  EXPECT_EQ(feature(27, kWest, kLeft), kPatrolCatchAllFeature);  // turning away
  EXPECT_EQ(feature(27, kNorth, kRight), kPatrolCatchAllFeature);
  EXPECT_EQ(feature(27, kEast, kForward), kPatrolMoveForwardFeature);
  EXPECT_EQ(feature(27, kNorth, kForward), kPatrolCatchAllFeature);  // into the wall
  EXPECT_EQ(feature(27, kEast, kStop), kPatrolCatchAllFeature);
  // The north corner, distance 8: turning from north to west counts as towards the south.
  EXPECT_EQ(feature(7, kNorth, kLeft), 8);
  EXPECT_EQ(feature(7, kEast, kRight), 8);
  EXPECT_EQ(feature(7, kSouth, kRight), kPatrolCatchAllFeature);
  // No turn-back feature in the centre (no direction) or at the far ends (distance 15).
  for (std::int32_t h = 0; h < 4; ++h) {
    for (const PatrolAction a : {kLeft, kRight}) {
      EXPECT_EQ(feature(kPatrolCentreCell, static_cast<PatrolHeading>(h), a), kPatrolCatchAllFeature);
      EXPECT_EQ(feature(0, static_cast<PatrolHeading>(h), a), kPatrolCatchAllFeature);
      EXPECT_EQ(feature(30, static_cast<PatrolHeading>(h), a), kPatrolCatchAllFeature);
    }
  }
  EXPECT_EQ(PatrolRewardFeature(124, kStop), kHidden);
}

TEST(PatrolDomain, TrueWeightsAreTheAppendixList) {
  std::vector<double> weights(16);
  ASSERT_EQ(PatrolTrueWeights(PatrolOptions{}, weights), Status::kOk);
  EXPECT_EQ(weights, (std::vector<double>{1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0.5, -1, -1, -1}));
  std::vector<double> wrong(15);
  EXPECT_EQ(PatrolTrueWeights(PatrolOptions{}, wrong), Status::kInvalidArgument);
}

TEST(PatrolDomain, OptimalPolicyMovesAndTurnsBackOnlyAtTheGoalCells) {
  const auto solved = SolveDefault();
  ASSERT_NE(solved, nullptr);
  for (std::int32_t s = 0; s < 124; ++s) {
    EXPECT_NE(solved->policy[static_cast<std::size_t>(s)], A(kStop)) << "state " << s;
  }
  // Walking the vertical hallway: forward both ways.
  for (std::int32_t c = 8; c <= 22; ++c) {
    EXPECT_EQ(solved->policy[static_cast<std::size_t>(S(c, kNorth))], A(kForward)) << "cell " << c;
    EXPECT_EQ(solved->policy[static_cast<std::size_t>(S(c, kSouth))], A(kForward)) << "cell " << c;
  }
  // The intended path from the centre: out to one goal cell, turn back, over to the other, and on.
  std::int32_t s = S(kPatrolCentreCell, kNorth);
  std::set<std::int32_t> cells;
  std::vector<std::int32_t> turn_back_cells;
  std::int32_t last_distance = 0;
  bool outward = true;
  for (int t = 0; t < 400; ++t) {
    const auto action = static_cast<PatrolAction>(solved->policy[static_cast<std::size_t>(s)]);
    const std::int32_t next = PatrolIntendedNext(s, action);
    const std::int32_t distance = PatrolCentreDistance(PatrolCellOf(next));
    if (distance < last_distance && outward) turn_back_cells.push_back(PatrolCellOf(s));
    if (distance != last_distance) outward = distance > last_distance;
    last_distance = distance;
    cells.insert(PatrolCellOf(next));
    s = next;
  }
  EXPECT_EQ(*cells.begin(), kPatrolGoalCells[0]);
  EXPECT_EQ(*cells.rbegin(), kPatrolGoalCells[1]);
  EXPECT_EQ(cells.size(), 25U);  // every cell from 3 to 27
  ASSERT_GE(turn_back_cells.size(), 4U);
  for (const std::int32_t c : turn_back_cells) {
    EXPECT_TRUE(c == kPatrolGoalCells[0] || c == kPatrolGoalCells[1]) << "turned back at " << c;
  }
  for (std::size_t i = 1; i < turn_back_cells.size(); ++i) {
    EXPECT_NE(turn_back_cells[i], turn_back_cells[i - 1]) << "patrols from end to end";
  }
}

TEST(PatrolDomain, SimulatedPatrolsFromRandomStartsReachBothGoalCells) {
  const auto solved = SolveDefault();
  ASSERT_NE(solved, nullptr);
  const MdpView mdp = solved->mdp.view();
  std::vector<double> stochastic(mdp.sizes.rows());
  ASSERT_EQ(DeterministicToStochastic(mdp, solved->policy, stochastic), Status::kOk);
  std::vector<std::byte> memory(SamplingWorkspace::Bytes(mdp.sizes) + 256);
  Arena arena(memory.data(), memory.size());
  SamplingWorkspace sampling;
  ASSERT_EQ(sampling.Create(arena, mdp.sizes), Status::kOk);
  ASSERT_EQ(PrepareSampling(mdp, stochastic, {}, sampling), Status::kOk);
  constexpr int kTrajectories = 40;
  constexpr int kLength = 120;
  auto set = std::make_unique<FixedTrajectories<kTrajectories, kTrajectories * kLength>>();
  Rng rng(2024);
  ASSERT_EQ(SampleTrajectories(mdp, sampling, kTrajectories, kLength, rng, *set), Status::kOk);
  int forwards = 0;
  int stops = 0;
  for (std::int32_t i = 0; i < kTrajectories; ++i) {
    bool north_goal = false;
    bool south_goal = false;
    std::int32_t first_cell = kHidden;
    for (const Step& step : set->Trajectory(i)) {
      const std::int32_t cell = PatrolCellOf(step.state);
      if (first_cell == kHidden) first_cell = cell;
      north_goal = north_goal || cell == kPatrolGoalCells[0];
      south_goal = south_goal || cell == kPatrolGoalCells[1];
      forwards += step.action == A(kForward) ? 1 : 0;
      stops += step.action == A(kStop) ? 1 : 0;
    }
    EXPECT_TRUE(north_goal && south_goal) << "trajectory " << i << " from cell " << first_cell;
  }
  EXPECT_EQ(stops, 0);
  EXPECT_GT(forwards, kTrajectories * kLength * 7 / 10);
}

TEST(PatrolDomain, TransitionFeaturesFollowADifferentialDrive) {
  PatrolMdp storage;
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, storage), Status::kOk);
  const MdpView mdp = storage.view();
  std::vector<std::int32_t> intended(496);
  std::vector<std::uint8_t> masks(496);
  ASSERT_EQ(PatrolTransitionFeatureTable(intended, masks), Status::kOk);
  std::set<std::uint8_t> distinct;
  bool left_without_right = false;
  bool right_without_left = false;
  for (std::int32_t s = 0; s < 124; ++s) {
    for (std::int32_t a = 0; a < 4; ++a) {
      const auto r = static_cast<std::size_t>(s * 4 + a);
      const auto action = static_cast<PatrolAction>(a);
      ASSERT_TRUE(mdp.IsApplicable(s, a));
      // psi is the MDP's intended outcome: reached with the success probability, or for sure.
      EXPECT_EQ(intended[r], PatrolIntendedNext(s, action));
      EXPECT_GE(mdp.Transition(s, a, intended[r]), 0.925 - 1e-15);
      EXPECT_EQ(masks[r], PatrolTransitionFeatureMask(s, action));
      EXPECT_NE(masks[r], 0) << "every state-action uses a feature";
      EXPECT_TRUE(masks[r] & kFloorBit) << "floor slip is used everywhere";
      const bool blocked = intended[r] == s;
      std::uint8_t expected = kFloorBit;
      if (action == kForward && !blocked) expected = kLeftBit | kRightBit | kNavigationBit | kFloorBit;
      if (action == kLeft) expected = kRightBit | kNavigationBit | kFloorBit;
      if (action == kRight) expected = kLeftBit | kNavigationBit | kFloorBit;
      EXPECT_EQ(masks[r], expected) << "s=" << s << " a=" << a;
      left_without_right = left_without_right || ((masks[r] & kLeftBit) && !(masks[r] & kRightBit));
      right_without_left = right_without_left || ((masks[r] & kRightBit) && !(masks[r] & kLeftBit));
      distinct.insert(masks[r]);
      std::int32_t uses[4] = {-1, -1, -1, -1};
      const std::int32_t n = PatrolTransitionFeatureUses(s, action, uses);
      std::uint8_t rebuilt = 0;
      for (std::int32_t k = 0; k < n; ++k) {
        if (k > 0) {
          EXPECT_LT(uses[k - 1], uses[k]);
        }
        rebuilt = static_cast<std::uint8_t>(rebuilt | (1U << uses[k]));
      }
      EXPECT_EQ(rebuilt, masks[r]);
    }
  }
  EXPECT_TRUE(left_without_right);
  EXPECT_TRUE(right_without_left);
  EXPECT_EQ(distinct.size(), 4U) << "one constraint per action (section 7.3.5)";
  EXPECT_STREQ(kPatrolTransitionFeatureNames[0], "left_wheel");
  EXPECT_STREQ(kPatrolTransitionFeatureNames[1], "right_wheel");
  EXPECT_STREQ(kPatrolTransitionFeatureNames[2], "navigation");
  EXPECT_STREQ(kPatrolTransitionFeatureNames[3], "floor");
  std::int32_t short_span[3];
  EXPECT_EQ(PatrolTransitionFeatureUses(0, kForward, short_span), 0);
  EXPECT_EQ(PatrolTransitionFeatureMask(124, kForward), 0);
  std::vector<std::int32_t> wrong(495);
  EXPECT_EQ(PatrolTransitionFeatureTable(wrong, masks), Status::kInvalidArgument);
}

TEST(PatrolDomain, FourHeadingsOfACellShareItsPosition) {
  PatrolOptions options;
  std::vector<double> positions(248);
  ASSERT_EQ(PatrolStatePositions(options, positions), Status::kOk);
  for (std::int32_t c = 0; c < kPatrolCells; ++c) {
    const PatrolCell at = kPatrolMap[static_cast<std::size_t>(c)];
    for (std::int32_t h = 0; h < 4; ++h) {
      const auto s = static_cast<std::size_t>(c * 4 + h);
      EXPECT_DOUBLE_EQ(positions[2 * s], at.x);
      EXPECT_DOUBLE_EQ(positions[2 * s + 1], at.y);
    }
  }
  // Within the Nearby States radius of 1 m: a cell's own four states and its neighbours'.
  const auto within = [&](std::int32_t s) {
    int count = 0;
    for (std::size_t n = 0; n < 124; ++n) {
      const double dx = positions[2 * n] - positions[2 * static_cast<std::size_t>(s)];
      const double dy = positions[2 * n + 1] - positions[2 * static_cast<std::size_t>(s) + 1];
      count += dx * dx + dy * dy <= kPatrolNearbyRadius * kPatrolNearbyRadius ? 1 : 0;
    }
    return count;
  };
  EXPECT_EQ(within(S(15, kEast)), 12);
  EXPECT_EQ(within(S(7, kEast)), 12);  // the corner: two neighbours, at right angles
  EXPECT_EQ(within(S(0, kEast)), 8);
  options.cell_size = 0.5;
  const PatrolPosition p = PatrolStatePosition(options, S(30, kWest));
  EXPECT_DOUBLE_EQ(p.x, 3.5);
  EXPECT_DOUBLE_EQ(p.y, -4.0);
  std::vector<double> wrong(247);
  EXPECT_EQ(PatrolStatePositions(options, wrong), Status::kInvalidArgument);
}

TEST(PatrolDomain, HeadingSectorsHaveBoundariesAtOddMultiplesOfAQuarterPi) {
  const double pi = 3.14159265358979323846;
  const auto e = static_cast<std::int32_t>(kEast);
  const auto n = static_cast<std::int32_t>(kNorth);
  const auto w = static_cast<std::int32_t>(kWest);
  const auto s = static_cast<std::int32_t>(kSouth);
  EXPECT_EQ(PatrolHeadingOfAngle(0.0), e);
  EXPECT_EQ(PatrolHeadingOfAngle(pi / 2), n);
  EXPECT_EQ(PatrolHeadingOfAngle(pi), w);
  EXPECT_EQ(PatrolHeadingOfAngle(-pi), w);
  EXPECT_EQ(PatrolHeadingOfAngle(-pi / 2), s);
  EXPECT_EQ(PatrolHeadingOfAngle(pi / 4 - 1e-9), e);
  EXPECT_EQ(PatrolHeadingOfAngle(pi / 4 + 1e-9), n);
  EXPECT_EQ(PatrolHeadingOfAngle(-pi / 4 + 1e-9), e);
  EXPECT_EQ(PatrolHeadingOfAngle(-pi / 4 - 1e-9), s);
  EXPECT_EQ(PatrolHeadingOfAngle(2 * pi + 0.1), e);
  EXPECT_EQ(PatrolHeadingOfAngle(-7 * pi / 2), n);
  EXPECT_EQ(PatrolHeadingOfAngle(std::nan("")), kHidden);
  // Motion: diagonals belong to the sector counter-clockwise of them.
  EXPECT_EQ(PatrolHeadingOfMotion(1, 0), e);
  EXPECT_EQ(PatrolHeadingOfMotion(1, 1), n);
  EXPECT_EQ(PatrolHeadingOfMotion(-1, 1), w);
  EXPECT_EQ(PatrolHeadingOfMotion(-1, -1), s);
  EXPECT_EQ(PatrolHeadingOfMotion(1, -1), e);
  EXPECT_EQ(PatrolHeadingOfMotion(0, 0), kHidden);
  EXPECT_EQ(PatrolHeadingOfMotion(0.2, -3), s);
  for (int i = 0; i < 720; ++i) {
    const double theta = -2 * pi + (static_cast<double>(i) + 0.37) * pi / 180.0;
    EXPECT_EQ(PatrolHeadingOfMotion(std::cos(theta), std::sin(theta)), PatrolHeadingOfAngle(theta))
        << "theta = " << theta;
  }
}

TEST(PatrolDomain, RejectsBadOptionsAndSmallStorage) {
  PatrolMdp storage;
  PatrolOptions probability;
  probability.success_probability = 1.5;
  EXPECT_EQ(BuildPatrolMdp(probability, storage), Status::kInvalidOptions);
  PatrolOptions discount;
  discount.discount = 1.0;
  EXPECT_EQ(BuildPatrolMdp(discount, storage), Status::kInvalidOptions);
  PatrolOptions size;
  size.cell_size = 0.0;
  EXPECT_EQ(BuildPatrolMdp(size, storage), Status::kInvalidOptions);
  PatrolOptions weight;
  weight.true_weights[3] = std::nan("");
  EXPECT_EQ(BuildPatrolMdp(weight, storage), Status::kInvalidOptions);
  auto small = std::make_unique<FixedMdp<100, 4, 2, 16>>();
  EXPECT_EQ(BuildPatrolMdp(PatrolOptions{}, *small), Status::kCapacityExceeded);
  auto one_slot = std::make_unique<FixedMdp<124, 4, 1, 16>>();
  EXPECT_EQ(BuildPatrolMdp(PatrolOptions{}, *one_slot), Status::kCapacityExceeded);
}


/// The hand-made logs' states: A, the first hallway state whose Forward moves; B, where a Right
/// turn at A leads; C, where a Forward move from A leads.
struct TurnStates {
  std::int32_t a = 0, b = 0, c = 0;
};
TurnStates FirstTurnStates() {
  TurnStates t;
  while (PatrolIntendedNext(t.a, PatrolAction::kForward) == t.a) ++t.a;
  t.b = PatrolIntendedNext(t.a, PatrolAction::kRight);
  t.c = PatrolIntendedNext(t.a, PatrolAction::kForward);
  return t;
}

// LearnPatrolDynamics, the transition learner irl patrol and the firmware share, on a hand-made
// log, with the rates as seen (the dissertation's program): at a hallway state A the patroller turns Right twice, the first turn failing (it stays:
// the Stop error model), turns Left back, and moves Forward twice, the first move failing. Right
// and Forward, the two sets with the left wheel, each succeed once in two; Left, the one with
// the right wheel and not the left, succeeds. So the left wheel is learned at about 0.5, the
// right wheel at 1, and Stop is the likeliest error model.
TEST(PatrolDynamics, LearnsAWeakLeftWheelFromTheFailuresOfTheSetsThatUseIt) {
  const TurnStates at = FirstTurnStates();
  const std::int32_t a = at.a, b = at.b, c = at.c;
  ASSERT_EQ(PatrolIntendedNext(b, PatrolAction::kLeft), a);
  FixedTrajectories<1, 8> log;
  ASSERT_EQ(log.Begin(0), Status::kOk);
  const auto right = static_cast<std::int32_t>(PatrolAction::kRight);
  const auto left = static_cast<std::int32_t>(PatrolAction::kLeft);
  const auto forward = static_cast<std::int32_t>(PatrolAction::kForward);
  for (const Step x : {Step{a, right}, Step{a, right}, Step{b, left}, Step{a, forward}, Step{a, forward}, Step{c, forward}}) {
    ASSERT_EQ(log.Append(x), Status::kOk);
  }
  auto table = std::make_unique<TransitionFeatures<kPatrolStates, kPatrolActions>>();
  ASSERT_EQ(BuildPatrolTransitionModel(*table), Status::kOk);
  std::array<FeatureConstraint, kPatrolActions> constraints{};
  std::vector<std::byte> memory(PatrolDynamicsBytes(kPatrolActions));
  Arena arena(memory.data(), memory.size());
  std::vector<double> xy(2 * static_cast<std::size_t>(kPatrolStates));
  std::vector<double> p(kPatrolTransitionFeatures);
  PatrolDynamicsEstimate estimate;
  ASSERT_EQ(LearnPatrolDynamics(*table, log, constraints, arena, xy, p, &estimate, PatrolDynamicsOptions::AsSeen()),
            Status::kOk);
  EXPECT_EQ(estimate.counts.transitions, 5);
  EXPECT_EQ(estimate.counts.successes, 3);
  EXPECT_EQ(estimate.counts.constraints, 3);
  EXPECT_NEAR(p[static_cast<std::size_t>(PatrolTransitionFeature::kLeftWheel)], 0.5, 0.05);
  EXPECT_NEAR(p[static_cast<std::size_t>(PatrolTransitionFeature::kRightWheel)], 1.0, 0.05);
  EXPECT_EQ(estimate.error_model.best, ErrorModel::kStop);

  // Nothing seen: every probability 1 and no constraint.
  FixedTrajectories<1, 8> empty;
  ASSERT_EQ(LearnPatrolDynamics(*table, empty, constraints, arena, xy, p, &estimate), Status::kOk);
  EXPECT_EQ(estimate.counts.constraints, 0);
  for (const double x : p) EXPECT_EQ(x, 1.0);
  // Too small a constraint buffer, and wrong sizes, are refused.
  std::array<FeatureConstraint, 1> one{};
  EXPECT_EQ(LearnPatrolDynamics(*table, log, one, arena, xy, p, &estimate), Status::kCapacityExceeded);
  std::vector<double> three(3);
  EXPECT_EQ(LearnPatrolDynamics(*table, log, constraints, arena, xy, three, &estimate), Status::kInvalidArgument);
  EXPECT_EQ(LearnPatrolDynamics(*table, log, constraints, arena, xy, p, nullptr), Status::kInvalidArgument);
}

// The Beta prior of LearnPatrolDynamics's default: Right and Left turns between hallway states A
// and B, three of each and all successful, then three Forward moves at A of which the first two
// fail. As seen, each turn's rate is 1, which pins every feature of its set (left wheel,
// navigation and floor; right wheel, navigation and floor) at 1, so the forward moves' set has
// nothing left to learn and forward moves are predicted to succeed always, although 2 of the 3
// seen failed. Under the prior the turns' rate is 3.5 / 4 and the forward moves' 1.5 / 4, and
// the learned forward move (the product of all four) comes out between the two, far below 1.
TEST(PatrolDynamics, APriorKeepsTurnsThatAlwaysSucceededFromPinningEveryFeature) {
  const TurnStates at = FirstTurnStates();
  const std::int32_t a = at.a, b = at.b, c = at.c;
  ASSERT_EQ(PatrolIntendedNext(b, PatrolAction::kLeft), a);
  const auto right = static_cast<std::int32_t>(PatrolAction::kRight);
  const auto left = static_cast<std::int32_t>(PatrolAction::kLeft);
  const auto forward = static_cast<std::int32_t>(PatrolAction::kForward);
  FixedTrajectories<1, 16> log;
  ASSERT_EQ(log.Begin(0), Status::kOk);
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(log.Append(Step{a, right}), Status::kOk);
    ASSERT_EQ(log.Append(Step{b, left}), Status::kOk);
  }
  for (const Step x : {Step{a, forward}, Step{a, forward}, Step{a, forward}, Step{c, forward}}) {
    ASSERT_EQ(log.Append(x), Status::kOk);
  }
  auto table = std::make_unique<TransitionFeatures<kPatrolStates, kPatrolActions>>();
  ASSERT_EQ(BuildPatrolTransitionModel(*table), Status::kOk);
  std::array<FeatureConstraint, kPatrolActions> constraints{};
  std::vector<std::byte> memory(PatrolDynamicsBytes(kPatrolActions));
  std::vector<double> xy(2 * static_cast<std::size_t>(kPatrolStates));
  std::vector<double> p(kPatrolTransitionFeatures);
  PatrolDynamicsEstimate estimate;
  const auto forward_rate = [&](const PatrolDynamicsOptions& options) {
    Arena arena(memory.data(), memory.size());
    EXPECT_EQ(LearnPatrolDynamics(*table, log, constraints, arena, xy, p, &estimate, options), Status::kOk);
    EXPECT_EQ(estimate.counts.transitions, 9);  // the counts as seen, whatever the prior
    EXPECT_EQ(estimate.counts.successes, 7);
    return table->IntendedProbability(a, forward, p);
  };
  EXPECT_EQ(forward_rate(PatrolDynamicsOptions::AsSeen()), 1.0);
  for (const double x : p) EXPECT_EQ(x, 1.0);
  const PatrolDynamicsOptions options;
  EXPECT_EQ(options.prior, kPatrolTransitionPrior);
  EXPECT_EQ(options.prior, 0.5);
  const double learned = forward_rate(options);
  EXPECT_GT(learned, 1.5 / 4.0);
  EXPECT_LT(learned, 3.5 / 4.0);
  // The prior alone, every constraint weighed alike, moves it too.
  EXPECT_LT(forward_rate(PatrolDynamicsOptions{0.5, false}), 3.5 / 4.0);
  // A negative pseudo-count is refused.
  Arena arena(memory.data(), memory.size());
  EXPECT_EQ(LearnPatrolDynamics(*table, log, constraints, arena, xy, p, &estimate, PatrolDynamicsOptions{-1.0, true}),
            Status::kInvalidArgument);
}

}  // namespace
}  // namespace irl
