// One attempt of the patrol penetration task on the host (irl/host/patrol.hpp), with the clock
// frozen so that every figure is the same on every machine.
#include "irl/host/patrol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "irl/irl.hpp"

namespace irl::host {
namespace {

PatrolRunOptions Frozen(PatrolMethod method, std::uint64_t seed) {
  PatrolRunOptions o;
  o.method = method;
  o.seed = seed;
  o.rollouts = 64;
  o.frozen_clock = true;
  return o;
}

/// Attempts out of `seeds` that reach the goal.
int Successes(PatrolMethod method, int seeds) {
  int reached = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const PatrolRunResult r = RunPatrolAttempt(Frozen(method, static_cast<std::uint64_t>(seed)));
    const PatrolAttemptOutcome& o = r.outcome;
    EXPECT_EQ(int{o.goal_reached} + int{o.detected} + int{o.timed_out}, 1) << "seed " << seed;
    reached += o.goal_reached ? 1 : 0;
  }
  return reached;
}

TEST(PatrolAttempt, KnowingThePatrollersBeatsARandomStartByFar) {
  // Known Policy predicts from the true policies and equilibrium; Random ignores what it saw.
  // Measured on seeds 1..40 at observability 0.5 after 180 s: 29 and 4 reach the goal.
  const int known = Successes(PatrolMethod::kKnownPolicy, 40);
  const int random = Successes(PatrolMethod::kRandom, 40);
  EXPECT_EQ(known, 29);
  EXPECT_EQ(random, 4);
}

TEST(PatrolAttempt, ASingleProjectionPredictsWorseThanTheAverageOfMany) {
  // The dissertation's single projection (A.1.2) against 64: 12 and 29 of 40 with Known Policy.
  int single = 0;
  for (int seed = 1; seed <= 40; ++seed) {
    PatrolRunOptions o = Frozen(PatrolMethod::kKnownPolicy, static_cast<std::uint64_t>(seed));
    o.rollouts = 1;
    single += RunPatrolAttempt(o).outcome.goal_reached ? 1 : 0;
  }
  EXPECT_EQ(single, 12);
}

TEST(PatrolAttempt, LeavingAtTheEarliestPositiveStartReachesTheGoalLessOften) {
  // The first step at which leaving has a positive expected value, against the plan's own best
  // start: 17 and 29 of 40 with 64 projections (7 and 12 with one).
  int earliest = 0;
  for (int seed = 1; seed <= 40; ++seed) {
    PatrolRunOptions o = Frozen(PatrolMethod::kKnownPolicy, static_cast<std::uint64_t>(seed));
    o.start_rule = PatrolStartRule::kEarliestPositive;
    earliest += RunPatrolAttempt(o).outcome.goal_reached ? 1 : 0;
  }
  EXPECT_EQ(earliest, 17);
}

/// Where a patroller that always succeeds turns back when it follows the optimal policy of
/// `weights` from cell 4 facing east: the hallway cells at which its walk changes direction.
std::vector<std::int32_t> TurningCells(std::span<const double> weights) {
  auto mdp = std::make_unique<PatrolMdp>();
  PatrolOptions options;
  options.success_probability = 1.0;
  EXPECT_EQ(BuildPatrolMdp(options, *mdp), Status::kOk);
  std::vector<double> reward(mdp->view().sizes.rows()), values(kPatrolStates), scratch(kPatrolStates);
  std::vector<std::int32_t> policy(kPatrolStates);
  EXPECT_EQ(ComputeReward(mdp->view(), weights, reward), Status::kOk);
  ValueIterationWorkspace vi;
  vi.next_values = scratch;
  EXPECT_EQ(SolveValueIteration(mdp->view(), reward, {}, vi, values, policy, nullptr), Status::kOk);
  std::vector<std::int32_t> cells;
  std::int32_t s = PatrolState(4, PatrolHeading::kEast);
  for (int t = 0; t < 120; ++t) {
    s = PatrolIntendedNext(s, static_cast<PatrolAction>(policy[static_cast<std::size_t>(s)]));
    if (cells.empty() || cells.back() != PatrolCellOf(s)) cells.push_back(PatrolCellOf(s));
  }
  std::vector<std::int32_t> turns;
  for (std::size_t k = 1; k + 1 < cells.size(); ++k) {
    if ((cells[k] - cells[k - 1]) * (cells[k + 1] - cells[k]) < 0) turns.push_back(cells[k]);
  }
  std::sort(turns.begin(), turns.end());
  turns.erase(std::unique(turns.begin(), turns.end()), turns.end());
  return turns;
}

TEST(R13PatrolHiddenDataEm, AWeakPriorLetsHiddenDataEmFindWhereThePatrollersTurn) {
  // One 90-step observation per patroller: under irl learn's prior (precision 3) Hidden Data EM's
  // weights predict patrollers that turn at the corners and walk the vertical hallway only;
  // under the patrol's default (0.03) most turn at the goal cells 3 and 27, as the true ones do.
  // On seeds 1-10 (20 patrollers): 13 and 0 turn at 3 and 27; on seeds 1-4 (8 patrollers) 5 and 0.
  EXPECT_EQ(TurningCells(kPatrolTrueWeights), (std::vector<std::int32_t>{3, 27}));
  int weak = 0, strong = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    PatrolRunOptions o = Frozen(PatrolMethod::kHdemGibbs, static_cast<std::uint64_t>(seed));
    EXPECT_EQ(o.l2, 0.03);
    const PatrolRunResult a = RunPatrolAttempt(o);
    o.l2 = 3.0;
    const PatrolRunResult b = RunPatrolAttempt(o);
    for (std::size_t i = 0; i < 2; ++i) {
      const auto route = [&](const PatrolRunResult& r) {
        return TurningCells(std::span<const double>(r.weights).subspan(i * kPatrolFeatures, kPatrolFeatures));
      };
      weak += route(a) == std::vector<std::int32_t>{3, 27} ? 1 : 0;
      strong += route(b) == std::vector<std::int32_t>{3, 27} ? 1 : 0;
    }
  }
  EXPECT_EQ(weak, 5);
  EXPECT_EQ(strong, 0);
}

TEST(R13PatrolHiddenDataEm, TheEquilibriumLearnedIsTheOnePlayedMoreOftenTheMoreIsSeen) {
  // Beyond the dissertation (section 8.1): mhdem-int makes the equilibrium in use a latent
  // variable of Hidden Data EM's E-step, so that it is learned with the weights instead of given.
  // How often it names the one the patrollers play, (Sidestep, Stop), on seeds 1-8 after 180 s
  // with the clock frozen: 2, 7, 8 and 8 times at observability 0.25, 0.5, 0.75 and 1 (with the
  // clock charged, R13's 20 attempts a point: 5, 13, 15 and 20). Asserted at the first and last
  // levels:
  const auto named = [](double observability) {
    int n = 0;
    for (int seed = 1; seed <= 8; ++seed) {
      PatrolRunOptions o = Frozen(PatrolMethod::kMhdemInt, static_cast<std::uint64_t>(seed));
      o.observability = observability;
      const PatrolRunResult r = RunPatrolAttempt(o);
      EXPECT_EQ(r.omega.size(), 5u);
      n += r.equilibrium == r.true_equilibrium ? 1 : 0;
    }
    return n;
  };
  EXPECT_EQ(named(0.25), 2);
  EXPECT_EQ(named(1.0), 8);
}

/// R15's attempts: the second patroller's left wheel at 0.5, observability 0.5, 180 s observed.
PatrolRunResult DamagedWheelAttempt(PatrolMethod method, int seed) {
  PatrolRunOptions o = Frozen(method, static_cast<std::uint64_t>(seed));
  o.damaged_left_wheel = 0.5;
  return RunPatrolAttempt(o);
}

TEST(R15DamagedWheel, DbnEmFindsNoPlanWhereTransitionFeaturesDo) {
  // Section 7.3.4: DBN_EM, a table per state-action with no features shared among them, has
  // nothing but its own completions to learn the rows at hidden states from, and none at all
  // for a state-action that is never taken: the full table spreads a patroller there over the
  // whole map, and the observer finds no safe start before the time limit.
  // Measured on seeds 1-40 (docs/gallery/r15_success.csv): the full table timed out in 30
  // attempts, the table over the neighbouring states in 22, mIRL*/T+Int in 1. The full table
  // learns slowly (every row has 124 outcomes, 25 times the others' 5), so it is run on seeds 1
  // and 3 only: both time out, and mIRL*/T+Int reaches the goal on seed 3; on seeds 1-8 the
  // neighbours' table times out 6 times, mIRL*/T+Int never.
  EXPECT_EQ(PatrolRunOptions{}.dbn_candidates, PatrolDbnCandidates::kAllStates);
  int full = 0, features = 0, neighbours = 0;
  for (const int seed : {1, 3}) full += DamagedWheelAttempt(PatrolMethod::kDbnEm, seed).outcome.timed_out ? 1 : 0;
  EXPECT_TRUE(DamagedWheelAttempt(PatrolMethod::kMirlStarTInt, 3).outcome.goal_reached);
  for (int seed = 1; seed <= 8; ++seed) {
    features += DamagedWheelAttempt(PatrolMethod::kMirlStarTInt, seed).outcome.timed_out ? 1 : 0;
  }
  for (int seed = 1; seed <= 8; ++seed) {
    PatrolRunOptions o = Frozen(PatrolMethod::kDbnEm, static_cast<std::uint64_t>(seed));
    o.damaged_left_wheel = 0.5;
    o.dbn_candidates = PatrolDbnCandidates::kNeighbours;
    neighbours += RunPatrolAttempt(o).outcome.timed_out ? 1 : 0;
  }
  EXPECT_EQ(full, 2);
  EXPECT_EQ(features, 0);
  EXPECT_EQ(neighbours, 6);
}

TEST(R15DamagedWheel, KnownRewardWithTheLearnedTBeatsEveryFixedT) {
  // Fig. 7.17a's Known R/T against Known R: the true weights, T learned from the observations or
  // fixed at 70 to 95 %. On seeds 1-40: 27 against 17, 12, 8 and 7; on seeds 1-8, 4 against 2,
  // 1, 0 and 1.
  const auto reached = [](PatrolMethod method) {
    int n = 0;
    for (int seed = 1; seed <= 8; ++seed) n += DamagedWheelAttempt(method, seed).outcome.goal_reached ? 1 : 0;
    return n;
  };
  EXPECT_EQ(reached(PatrolMethod::kKnownRT), 4);
  EXPECT_EQ(reached(PatrolMethod::kKnownR70), 2);
  EXPECT_EQ(reached(PatrolMethod::kKnownR80), 1);
  EXPECT_EQ(reached(PatrolMethod::kKnownR90), 0);
  EXPECT_EQ(reached(PatrolMethod::kKnownR95), 1);
}

TEST(PatrolAttempt, TheSummaryHasTheOutcomeTheWeightsAndTheAccuracy) {
  const PatrolRunOptions o = Frozen(PatrolMethod::kKnownPolicy, 3);
  const PatrolRunResult r = RunPatrolAttempt(o);
  EXPECT_TRUE(r.outcome.goal_reached);
  ASSERT_EQ(r.weights.size(), 2u * kPatrolFeatures);
  for (std::size_t f = 0; f < kPatrolFeatures; ++f) EXPECT_EQ(r.weights[kPatrolFeatures + f], kPatrolTrueWeights[f]);
  ASSERT_EQ(r.lba.size(), 2u);
  EXPECT_EQ(r.lba[0], 1.0);
  EXPECT_EQ(r.equilibrium, (std::vector<std::int32_t>{0, 4}));
  EXPECT_EQ(r.visible_cells.size(), 16u);
  EXPECT_GT(r.observed_steps, 0);
  const std::string json = PatrolResultJson(o, r);
  for (const char* key : {"\"goal_reached\":true", "\"detected\":false", "\"timed_out\":false", "\"mission_seconds\":",
                          "\"learning_seconds\":0.0", "\"lba\":1.0", "\"weights\":[[1.0,-1.0", "\"path\":[[-7,8],[-6,8]"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

TEST(PatrolAttempt, BadOptionsAreRefusedWithTheirFlag) {
  PatrolRunOptions o = Frozen(PatrolMethod::kRandom, 1);
  o.map = "large";
  EXPECT_THROW((void)RunPatrolAttempt(o), std::invalid_argument);
  o = Frozen(PatrolMethod::kRandom, 1);
  o.observe_seconds = 1300.0;
  EXPECT_THROW((void)RunPatrolAttempt(o), std::invalid_argument);
  o = Frozen(PatrolMethod::kRandom, 1);
  o.cpu_scale = 0.0;
  EXPECT_THROW((void)RunPatrolAttempt(o), std::invalid_argument);
  EXPECT_EQ(FindPatrolMethod("mirl-star-int")->method, PatrolMethod::kMirlStarInt);
  EXPECT_EQ(FindPatrolMethod("mirl"), nullptr);
}

}  // namespace
}  // namespace irl::host
