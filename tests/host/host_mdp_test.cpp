// The vector-backed containers and the built-in example gridworld.

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "irl/host/example.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace irl::host {
namespace {

TEST(HostMdp, AllocatesItsSizesAndStartsReset) {
  HostMdp mdp(MdpSizes{3, 2, 2, 1}, 0.5);
  ASSERT_EQ(mdp.reset_status(), Status::kOk);
  const MdpView view = mdp.view();
  EXPECT_EQ(view.num_states(), 3);
  EXPECT_EQ(view.num_actions(), 2);
  EXPECT_EQ(view.max_successors(), 2);
  EXPECT_EQ(view.num_features(), 1);
  EXPECT_EQ(view.discount, 0.5);
  EXPECT_EQ(view.next.size(), 12u);
  EXPECT_EQ(view.features.size(), 6u);
  for (std::int32_t s = 0; s < 3; ++s) {
    EXPECT_DOUBLE_EQ(view.initial[static_cast<std::size_t>(s)], 1.0 / 3.0);
    for (std::int32_t a = 0; a < 2; ++a) EXPECT_FALSE(view.IsApplicable(s, a));
  }
}

TEST(HostMdp, ResetsWithinItsCapacityButNotBeyond) {
  HostMdp mdp(MdpSizes{3, 2, 2, 1});
  EXPECT_EQ(mdp.Reset(MdpSizes{2, 2, 1, 1}, 0.9), Status::kOk);
  EXPECT_EQ(mdp.sizes().states, 2);
  EXPECT_EQ(mdp.Reset(MdpSizes{4, 2, 2, 1}, 0.9), Status::kCapacityExceeded);
  EXPECT_EQ(mdp.Reset(MdpSizes{3, 2, 3, 1}, 0.9), Status::kCapacityExceeded);
  EXPECT_EQ(mdp.capacity().states, 3);
}

TEST(HostMdp, ReportsSizesThatResetRefuses) {
  const HostMdp no_states(MdpSizes{0, 2, 2, 1});
  EXPECT_EQ(no_states.reset_status(), Status::kInvalidArgument);
  EXPECT_EQ(no_states.sizes().states, 0);
  const HostMdp too_many_successors(MdpSizes{2, 1, 256, 0});
  EXPECT_EQ(too_many_successors.reset_status(), Status::kInvalidArgument);
  const HostMdp bad_discount(MdpSizes{2, 1, 1, 0}, 1.5);
  EXPECT_EQ(bad_discount.reset_status(), Status::kInvalidArgument);
}

TEST(HostMdp, HoldsARandomMdpThatValidates) {
  RandomMdpOptions options;
  options.states = 40;
  options.actions = 3;
  options.max_successors = 5;
  options.features = 6;
  HostMdp mdp(options.sizes());
  std::vector<double> weights(6);
  Rng rng(11);
  ASSERT_EQ(GenerateRandomMdp(options, rng, mdp, weights), Status::kOk);
  EXPECT_EQ(ValidateMdp(mdp.view()), Status::kOk);
  EXPECT_EQ(mdp.view().num_states(), 40);
}

TEST(HostTrajectories, HoldsExactlyItsCapacities) {
  HostTrajectories set(2, 3);
  EXPECT_EQ(set.trajectory_capacity(), 2u);
  EXPECT_EQ(set.step_capacity(), 3u);
  ASSERT_EQ(set.Begin(4), Status::kOk);
  EXPECT_EQ(set.Append(Step{1, 0}), Status::kOk);
  EXPECT_EQ(set.Append(Step{kHidden, kHidden}), Status::kOk);
  ASSERT_EQ(set.Begin(5), Status::kOk);
  EXPECT_EQ(set.Append(Step{2, 1}), Status::kOk);
  EXPECT_EQ(set.Append(Step{2, 1}), Status::kCapacityExceeded);
  EXPECT_EQ(set.Begin(6), Status::kCapacityExceeded);
  EXPECT_EQ(set.size(), 2);
  EXPECT_EQ(set.total_steps(), 3);
  EXPECT_EQ(set.Agent(0), 4);
  EXPECT_EQ(set.Trajectory(0)[1], (Step{kHidden, kHidden}));
  EXPECT_EQ(set.Trajectory(1)[0], (Step{2, 1}));
}

TEST(HostArena, FitsTheWorkspacesItWasSizedFor) {
  HostArena memory(ValueIterationWorkspace::Bytes(100) + SoftValueIterationWorkspace::Bytes(100, 4));
  ValueIterationWorkspace hard;
  SoftValueIterationWorkspace soft;
  EXPECT_EQ(hard.Create(memory.arena(), 100), Status::kOk);
  EXPECT_EQ(soft.Create(memory.arena(), 100, 4), Status::kOk);
  EXPECT_EQ(hard.next_values.size(), 100u);
  ValueIterationWorkspace one_more;
  EXPECT_EQ(one_more.Create(memory.arena(), 100), Status::kCapacityExceeded);
}

TEST(ExampleGridworld, IsAValidFiveByFiveGridWithAnAbsorbingGoal) {
  std::vector<double> weights;
  const auto mdp = MakeExampleGridworld(&weights);
  ASSERT_NE(mdp, nullptr);
  const MdpView view = mdp->view();
  EXPECT_EQ(ValidateMdp(view), Status::kOk);
  EXPECT_EQ(view.num_states(), 25);
  EXPECT_EQ(view.num_actions(), 4);
  EXPECT_EQ(view.num_features(), 3);
  EXPECT_EQ(view.max_successors(), 3);
  EXPECT_EQ(weights, (std::vector<double>{1.0, -1.0, -0.1}));
  for (std::int32_t a = 0; a < 4; ++a) EXPECT_EQ(view.Transition(kExampleGoal, a, kExampleGoal), 1.0);
  // From the top-left corner, north stays with 0.8 + 0.1 (west into the wall) and slips east 0.1.
  EXPECT_DOUBLE_EQ(view.Transition(0, 0, 0), 0.9);
  EXPECT_DOUBLE_EQ(view.Transition(0, 0, 1), 0.1);
  // From the centre, east reaches cell 13 with 0.8 and slips to 7 and 17 with 0.1 each.
  EXPECT_DOUBLE_EQ(view.Transition(12, 1, 13), 0.8);
  EXPECT_DOUBLE_EQ(view.Transition(12, 1, 7), 0.1);
  EXPECT_DOUBLE_EQ(view.Transition(12, 1, 17), 0.1);
  EXPECT_EQ(view.Feature(12, 0, 1), 1.0);
  EXPECT_EQ(view.Feature(11, 0, 1), 0.0);
  EXPECT_EQ(view.Feature(kExampleGoal, 2, 0), 1.0);
  EXPECT_EQ(view.Feature(kExampleGoal, 2, 2), 0.0);
  EXPECT_DOUBLE_EQ(view.initial[20] + view.initial[21] + view.initial[22] + view.initial[23] + view.initial[24], 1.0);
  EXPECT_EQ(view.initial[0], 0.0);
}

TEST(ExampleGridworld, GoalIsWorthOneOverOneMinusTheDiscount) {
  std::vector<double> weights;
  const auto mdp = MakeExampleGridworld(&weights);
  ASSERT_NE(mdp, nullptr);
  const MdpView view = mdp->view();
  std::vector<double> reward(view.sizes.rows());
  ASSERT_EQ(ComputeReward(view, weights, reward), Status::kOk);
  HostArena memory(ValueIterationWorkspace::Bytes(25));
  ValueIterationWorkspace workspace;
  ASSERT_EQ(workspace.Create(memory.arena(), 25), Status::kOk);
  std::vector<double> values(25);
  std::vector<std::int32_t> policy(25);
  ASSERT_EQ(SolveValueIteration(view, reward, {}, workspace, values, policy, nullptr), Status::kOk);
  EXPECT_NEAR(values[kExampleGoal], 10.0, 1e-8);
  EXPECT_EQ(policy[3], 1);  // left of the goal: east
  EXPECT_EQ(policy[9], 0);  // below the goal: north
  EXPECT_GT(values[9], values[12]);  // next to the goal beats a hazard
}

}  // namespace
}  // namespace irl::host
