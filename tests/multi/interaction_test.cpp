// The interaction game's equilibria, the interaction rule, the joint simulation and projection.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <cstdint>
#include <vector>

#include "multi_support.hpp"

namespace irl {
namespace {

using testing::CorridorWorld;
using testing::JointSet;
using testing::kSidestep;
using testing::kStop;
using testing::kTurnAround;

// Table 6.1, rows and columns Sidestep, Turn left, Turn right, Turn around, Stop.
constexpr std::array<double, 50> kTable61 = {
    5, 5, 5, 1, 5, 1, 5, 5, 5, 5,  //
    1, 5, 1, 1, 1, 1, 1, 2, 1, 0,  //
    1, 5, 1, 1, 1, 1, 1, 2, 1, 0,  //
    5, 5, 2, 1, 2, 1, 2, 2, 2, 0,  //
    5, 5, 0, 1, 0, 1, 0, 2, 0, 0};

TEST(InteractionGame, Table61HasExactlyItsFiveBoldEquilibria) {
  const InteractionGame game{5, kTable61};
  std::array<std::int32_t, 50> profiles{};
  std::int32_t count = 0;
  ASSERT_EQ(FindPureEquilibria(game, 2, profiles, &count), Status::kOk);
  ASSERT_EQ(count, 5);
  // (Sidestep, Sidestep), (Sidestep, Turn around), (Sidestep, Stop), (Turn around, Sidestep),
  // (Stop, Sidestep): the bold entries.
  const std::array<std::int32_t, 10> bold = {0, 0, 0, 3, 0, 4, 3, 0, 4, 0};
  for (std::size_t i = 0; i < bold.size(); ++i) EXPECT_EQ(profiles[i], bold[i]) << i;
}

TEST(InteractionGame, KnownGamesHaveTheirEquilibria) {
  std::array<std::int32_t, 64> profiles{};
  std::int32_t count = -1;
  // Prisoner's dilemma (0 cooperate, 1 defect): only mutual defection.
  const std::array<double, 8> dilemma = {3, 3, 0, 5, 5, 0, 1, 1};
  ASSERT_EQ(FindPureEquilibria(InteractionGame{2, dilemma}, 2, profiles, &count), Status::kOk);
  ASSERT_EQ(count, 1);
  EXPECT_EQ(profiles[0], 1);
  EXPECT_EQ(profiles[1], 1);
  // Matching pennies: no pure equilibrium.
  const std::array<double, 8> pennies = {1, -1, -1, 1, -1, 1, 1, -1};
  ASSERT_EQ(FindPureEquilibria(InteractionGame{2, pennies}, 2, profiles, &count), Status::kOk);
  EXPECT_EQ(count, 0);
  // Coordination among three players, every pair playing it: all equal, and nothing else.
  const std::array<double, 8> coordinate = {2, 2, 0, 0, 0, 0, 1, 1};
  ASSERT_EQ(FindPureEquilibria(InteractionGame{2, coordinate}, 3, profiles, &count), Status::kOk);
  ASSERT_EQ(count, 2);
  const std::array<std::int32_t, 6> expected = {0, 0, 0, 1, 1, 1};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(profiles[i], expected[i]);
}

TEST(InteractionGame, ReportsTheCountWhenTheOutputIsTooSmall) {
  std::array<std::int32_t, 4> profiles{};
  std::int32_t count = 0;
  EXPECT_EQ(FindPureEquilibria(InteractionGame{5, kTable61}, 2, profiles, &count), Status::kCapacityExceeded);
  EXPECT_EQ(count, 5);
  EXPECT_EQ(profiles[2], 0);  // the second profile, (Sidestep, Turn around), was written
  EXPECT_EQ(profiles[3], 3);
}

TEST(InteractionGame, RejectsBadGames) {
  std::array<std::int32_t, 64> profiles{};
  std::int32_t count = 0;
  EXPECT_EQ(FindPureEquilibria(InteractionGame{5, kTable61}, 1, profiles, &count), Status::kInvalidArgument);
  EXPECT_EQ(FindPureEquilibria(InteractionGame{4, kTable61}, 2, profiles, &count), Status::kInvalidArgument);
  std::array<double, 8> bad = {1, 1, 1, 1, 1, 1, 1, std::nan("")};
  EXPECT_EQ(FindPureEquilibria(InteractionGame{2, bad}, 2, profiles, &count), Status::kInvalidArgument);
  // 9 agents: more than kMaxAgents.
  EXPECT_EQ(FindPureEquilibria(InteractionGame{5, kTable61}, 9, profiles, &count), Status::kInvalidArgument);
}

TEST(InteractionModel, AgentsMeetAtOnePlaceOrBySwapping) {
  const testing::CorridorInteraction data;
  const InteractionModel m = data.model();
  EXPECT_TRUE(m.Meet(6, 7, kHidden, kHidden));     // cell 3, both headings
  EXPECT_FALSE(m.Meet(6, 8, kHidden, kHidden));    // cells 3 and 4
  EXPECT_TRUE(m.Meet(8, 7, 6, 9));                 // from cells 3, 4 to 4, 3: swapped
  EXPECT_FALSE(m.Meet(8, 11, 6, 9));               // 3 -> 4 and 4 -> 5: no swap
  EXPECT_EQ(m.Action(kTurnAround, 0), 1);
  EXPECT_EQ(m.Action(kTurnAround, 1), 0);
  EXPECT_EQ(m.Action(kTurnAround, 5), 0);  // the last action repeats
}

TEST(InteractionModel, ValidationNamesWhatIsWrong) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  InteractionModel m = world.model();
  InteractionDefect d;
  EXPECT_EQ(ValidateInteraction(m, world.mdps, &d), Status::kOk);
  m.completion = 0.0;
  EXPECT_EQ(ValidateInteraction(m, world.mdps, &d), Status::kInvalidArgument);
  m = world.model();
  std::array<std::int32_t, 4> actions{0, 1, 3, 2};  // action 3 does not exist
  m.strategy_actions = actions;
  EXPECT_EQ(ValidateInteraction(m, world.mdps, &d), Status::kIndexOutOfRange);
  EXPECT_EQ(d.agent, 0);
  EXPECT_EQ(d.strategy, 1);
  m = world.model();
  EXPECT_EQ(ValidateInteraction(m, std::span<const MdpView>(world.mdps).first(1), &d), Status::kInvalidArgument);
}

// Runs one joint episode and records, per step and agent, the state, action and whether the
// agent was interacting.
struct Record {
  std::int32_t state[2][200]{};
  std::int32_t action[2][200]{};
  bool interacting[2][200]{};
  int steps[2]{};
};

Status RunEpisode(const CorridorWorld& world, const InteractionModel& m, std::span<const std::int32_t> profile,
                  int length, Rng& rng, Record& r) {
  const std::array<std::int32_t, 2> start{kHidden, kHidden};
  const std::array<std::int32_t, 2> steps{length, length};
  return SimulateJointEpisode(m, world.joint(profile), start, steps, rng,
                              [&](int agent, std::int32_t t, Step x, bool interacting) {
                                r.state[agent][t] = x.state;
                                r.action[agent][t] = x.action;
                                r.interacting[agent][t] = interacting;
                                r.steps[agent] = t + 1;
                              });
}

TEST(JointSimulation, InteractionsStartByTheRuleAndPlayTheStrategies) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const InteractionModel m = world.model();
  const std::array<std::int32_t, 2> profile{kTurnAround, kStop};
  Rng rng(11);
  int interactions = 0;
  for (int episode = 0; episode < 50; ++episode) {
    Record r;
    ASSERT_EQ(RunEpisode(world, m, profile, 120, rng, r), Status::kOk);
    ASSERT_EQ(r.steps[0], 120);
    int k = -1;  // step of agent 0's interaction
    for (int t = 0; t < 120; ++t) {
      // Both agents interact at the same steps (they start together and last as long).
      ASSERT_EQ(r.interacting[0][t], r.interacting[1][t]) << t;
      if (r.interacting[0][t]) {
        k = (t > 0 && r.interacting[0][t - 1] && k + 1 < m.length) ? k + 1 : 0;
        if (k == 0) {
          ++interactions;
          const bool meet = m.Meet(r.state[0][t], r.state[1][t], t > 0 ? r.state[0][t - 1] : kHidden,
                                   t > 0 ? r.state[1][t - 1] : kHidden);
          EXPECT_TRUE(meet) << "interaction without a meeting at step " << t;
        }
        EXPECT_EQ(r.action[0][t], m.Action(kTurnAround, k));
        EXPECT_EQ(r.action[1][t], m.Action(kStop, k));
      } else {
        EXPECT_EQ(r.action[0][t], world.policy[0][static_cast<std::size_t>(r.state[0][t])]);
        EXPECT_EQ(r.action[1][t], world.policy[1][static_cast<std::size_t>(r.state[1][t])]);
        k = -1;
      }
    }
  }
  EXPECT_GT(interactions, 50);  // the patrollers meet at least once an episode
}

// The share of interaction moves (Forward or Turn, which succeed with 0.9 alone) that change the
// state is completion * 0.9.
double InteractionMoveRate(double completion, std::uint64_t seed) {
  CorridorWorld world;
  InteractionModel m = world.model();
  m.completion = completion;
  const std::array<std::int32_t, 2> profile{kTurnAround, kTurnAround};
  Rng rng(seed);
  int moves = 0, changed = 0;
  for (int episode = 0; episode < 400; ++episode) {
    Record r;
    if (RunEpisode(world, m, profile, 60, rng, r) != Status::kOk) return -1.0;
    for (int i = 0; i < 2; ++i) {
      for (int t = 0; t + 1 < 60; ++t) {
        if (!r.interacting[i][t] || r.action[i][t] == 2) continue;
        const int s = r.state[i][t];
        const bool wall = r.action[i][t] == 0 && ((s % 2 == 0 && s / 2 == testing::kCells - 1) || (s % 2 == 1 && s / 2 == 0));
        if (wall) continue;
        ++moves;
        changed += r.state[i][t + 1] != s ? 1 : 0;
      }
    }
  }
  return moves > 0 ? static_cast<double>(changed) / moves : -1.0;
}

TEST(JointSimulation, MovesDuringAnInteractionCompleteWithIota) {
  for (const double iota : {0.33, 1.0}) {
    const double rate = InteractionMoveRate(iota, 5);
    const double p = iota * testing::kSuccess;
    // At least several hundred moves: five standard errors of a proportion.
    EXPECT_NEAR(rate, p, 5.0 * std::sqrt(p * (1 - p) / 400.0)) << "iota " << iota;
  }
}

TEST(JointSimulation, APairThatStaysTogetherInteractsOnce) {
  // Both agents stand still in the same state: one interaction of `length` steps, and no more.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  std::vector<double> stop(world.mdps[0].sizes.rows(), 0.0);
  for (int s = 0; s < testing::kCorridorStates; ++s) stop[world.mdps[0].Row(s, 2)] = 1.0;
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(PrepareSampling(world.mdps[static_cast<std::size_t>(i)], stop, {}, world.samplers[static_cast<std::size_t>(i)]),
              Status::kOk);
  }
  const InteractionModel m = world.model();
  const std::array<std::int32_t, 2> profile{kStop, kStop};
  const std::array<std::int32_t, 2> start{6, 6};
  const std::array<std::int32_t, 2> steps{20, 20};
  Rng rng(3);
  std::vector<int> interacting;
  ASSERT_EQ(SimulateJointEpisode(m, world.joint(profile), start, steps, rng,
                                 [&](int agent, std::int32_t t, Step, bool in) {
                                   if (agent == 0 && in) interacting.push_back(t);
                                 }),
            Status::kOk);
  EXPECT_EQ(interacting, (std::vector<int>{0, 1}));
}

TEST(JointSimulation, SamplingIsSeededAndProjectionCountsEveryStep) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const std::array<std::int32_t, 2> profile{kTurnAround, kSidestep};
  auto a = std::make_unique<JointSet>();
  auto b = std::make_unique<JointSet>();
  ASSERT_EQ(testing::SampleCorridor(world, profile, 6, 30, 9, {}, *a), Status::kOk);
  ASSERT_EQ(testing::SampleCorridor(world, profile, 6, 30, 9, {}, *b), Status::kOk);
  ASSERT_EQ(a->size(), 12);
  ASSERT_EQ(ValidateJointLayout(*a, 2), Status::kOk);
  for (std::int32_t k = 0; k < a->size(); ++k) {
    ASSERT_EQ(a->Trajectory(k).size(), 30u);
    for (std::size_t t = 0; t < 30; ++t) ASSERT_EQ(a->Trajectory(k)[t], b->Trajectory(k)[t]);
  }
  const std::size_t rows = world.mdps[0].sizes.rows();
  std::vector<double> counts(2 * rows), again(2 * rows), other(2 * rows);
  Rng r1(4), r2(4), r3(4);
  ASSERT_EQ(ProjectJoint(world.model(), world.joint(profile), *a, 8, r1, counts), Status::kOk);
  ASSERT_EQ(ProjectJoint(world.model(), world.joint(profile), *a, 8, r2, again), Status::kOk);
  const std::array<std::int32_t, 2> stop_first{kStop, kSidestep};
  ASSERT_EQ(ProjectJoint(world.model(), world.joint(stop_first), *a, 8, r3, other), Status::kOk);
  EXPECT_EQ(counts, again);
  EXPECT_NE(counts, other);
  for (int i = 0; i < 2; ++i) {
    double total = 0.0;
    for (std::size_t r = 0; r < rows; ++r) total += counts[static_cast<std::size_t>(i) * rows + r];
    EXPECT_NEAR(total, 30.0, 1e-9);  // each part's 30 steps, per joint trajectory
  }
}

TEST(JointSimulation, ObservedInteractionsAreMarkedAsSimulated) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const InteractionModel m = world.model();
  const std::array<std::int32_t, 2> profile{kTurnAround, kStop};
  Rng rng(21);
  Record r;
  ASSERT_EQ(RunEpisode(world, m, profile, 80, rng, r), Status::kOk);
  auto set = std::make_unique<JointSet>();
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(set->Begin(i), Status::kOk);
    for (int t = 0; t < 80; ++t) ASSERT_EQ(set->Append(Step{r.state[i][t], r.action[i][t]}), Status::kOk);
  }
  std::vector<std::uint8_t> flags(160);
  ASSERT_EQ(MarkObservedInteractions(m, *set, flags), Status::kOk);
  int marked = 0;
  for (int i = 0; i < 2; ++i) {
    for (int t = 0; t < 80; ++t) {
      EXPECT_EQ(flags[static_cast<std::size_t>(80 * i + t)] != 0, r.interacting[i][t]) << i << " " << t;
      marked += flags[static_cast<std::size_t>(80 * i + t)];
    }
  }
  EXPECT_GT(marked, 0);
  // With agent 1 never seen, no interaction can be.
  for (Step& x : set->MutableTrajectory(1)) x = Step{};
  ASSERT_EQ(MarkObservedInteractions(m, *set, flags), Status::kOk);
  for (std::size_t k = 0; k < 80; ++k) EXPECT_EQ(flags[k], 0) << k;
}

TEST(InteractionVisitation, Eq63MatchesTheSimulatedDiscountedVisitation) {
  // Long fully observed joint episodes with (Turn around, Sidestep): agent 0 turns back where it
  // meets agent 1. The piecewise visitation of Eq. 6.3, fed the interaction shares observed in
  // the same episodes, must give the episodes' own discounted visitation; the plain visitation
  // of the policy (no interaction) must not.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const InteractionModel m = world.model();
  const std::array<std::int32_t, 2> profile{kTurnAround, kSidestep};
  constexpr int kEpisodes = 1500;
  constexpr int kLength = 300;  // 0.95^300 < 2e-7: the rest of the discounted sum is negligible
  auto set = std::make_unique<FixedTrajectories<2 * kEpisodes, 2 * kEpisodes * kLength>>();
  Rng rng(17);
  std::vector<Step> scratch(2 * kLength);
  ASSERT_EQ(SampleJointTrajectories(m, world.joint(profile), kEpisodes, kLength, rng, scratch, *set), Status::kOk);
  const MdpView& mdp = world.mdps[0];
  const double discount = mdp.discount;
  std::vector<double> empirical(testing::kCorridorStates, 0.0);
  for (std::int32_t k = 0; k < set->size(); k += 2) {
    double w = 1.0;
    for (const Step& x : set->Trajectory(k)) {
      empirical[static_cast<std::size_t>(x.state)] += w / kEpisodes;
      w *= discount;
    }
  }
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(set->total_steps()));
  std::vector<double> rho(testing::kCorridorStates), sigma(mdp.sizes.rows());
  ASSERT_EQ(ObservedInteractionShares(m, *set, 0, 3, discount, flags, rho, sigma), Status::kOk);
  double interacting = 0.0;
  for (const double r : rho) interacting += r;
  EXPECT_GT(interacting, 0.1);
  std::vector<double> exact(testing::kCorridorStates), plain(testing::kCorridorStates), work(testing::kCorridorStates);
  const std::vector<double> none(testing::kCorridorStates, 0.0);
  ASSERT_EQ(InteractionVisitation(mdp, world.stochastic[0], rho, sigma, m.completion, mdp.initial, 1e-12, 5000, exact, work),
            Status::kOk);
  ASSERT_EQ(InteractionVisitation(mdp, world.stochastic[0], none, sigma, m.completion, mdp.initial, 1e-12, 5000, plain, work),
            Status::kOk);
  double with = 0.0, without = 0.0, total = 0.0;
  for (int s = 0; s < testing::kCorridorStates; ++s) {
    with += std::abs(exact[static_cast<std::size_t>(s)] - empirical[static_cast<std::size_t>(s)]);
    without += std::abs(plain[static_cast<std::size_t>(s)] - empirical[static_cast<std::size_t>(s)]);
    total += exact[static_cast<std::size_t>(s)];
  }
  EXPECT_NEAR(total, 1.0 / (1.0 - discount), 1e-6);
  std::printf("L1 distance to the simulated visitation: %.4f with Eq. 6.3, %.4f without (total %.1f)\n", with, without,
              total);
  EXPECT_LT(with, 0.01 * total);
  EXPECT_GT(without, 5.0 * with);
}

}  // namespace
}  // namespace irl
