#include "irl/mdp/mdp.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "irl/domains/random_mdp.hpp"

namespace irl {
namespace {

using SmallMdp = FixedMdp<4, 2, 3, 2>;

/// Two states, two actions (0 = stay, 1 = switch), all deterministic, one feature "in state 1".
Status BuildTwoState(SmallMdp& m) {
  IRL_RETURN_IF_ERROR(m.Reset(MdpSizes{2, 2, 1, 1}, 0.9));
  IRL_RETURN_IF_ERROR(m.AddTransition(0, 0, 0, 1.0));
  IRL_RETURN_IF_ERROR(m.AddTransition(0, 1, 1, 1.0));
  IRL_RETURN_IF_ERROR(m.AddTransition(1, 0, 1, 1.0));
  IRL_RETURN_IF_ERROR(m.AddTransition(1, 1, 0, 1.0));
  IRL_RETURN_IF_ERROR(m.SetFeature(1, 0, 0, 1.0));
  return m.SetFeature(1, 1, 0, 1.0);
}

TEST(Mdp, ValidModelPassesValidation) {
  SmallMdp m;
  ASSERT_EQ(BuildTwoState(m), Status::kOk);
  MdpDefect defect;
  EXPECT_EQ(ValidateMdp(m.view(), &defect), Status::kOk);
  EXPECT_EQ(defect.status, Status::kOk);
  EXPECT_DOUBLE_EQ(m.view().Transition(0, 1, 1), 1.0);
  EXPECT_DOUBLE_EQ(m.view().Transition(0, 1, 0), 0.0);
  EXPECT_DOUBLE_EQ(m.view().initial[0], 0.5);
}

TEST(Mdp, ResetRejectsSizesBeyondCapacity) {
  SmallMdp m;
  EXPECT_EQ(m.Reset(MdpSizes{5, 2, 3, 2}, 0.9), Status::kCapacityExceeded);
  EXPECT_EQ(m.Reset(MdpSizes{4, 3, 3, 2}, 0.9), Status::kCapacityExceeded);
  EXPECT_EQ(m.Reset(MdpSizes{4, 2, 4, 2}, 0.9), Status::kCapacityExceeded);
  EXPECT_EQ(m.Reset(MdpSizes{0, 2, 1, 2}, 0.9), Status::kInvalidArgument);
  EXPECT_EQ(m.Reset(MdpSizes{2, 2, 1, 0}, 1.5), Status::kInvalidArgument);
}

TEST(Mdp, AddTransitionMergesRepeatedSuccessorsAndRejectsOverflow) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{3, 1, 2, 0}, 0.5), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 1, 0.25), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 1, 0.25), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 2, 0.5), Status::kOk);
  EXPECT_EQ(m.view().SuccessorCount(0, 0), 2);
  EXPECT_DOUBLE_EQ(m.view().Transition(0, 0, 1), 0.5);
  EXPECT_EQ(m.AddTransition(0, 0, 0, 0.1), Status::kTooManySuccessors);
  EXPECT_EQ(m.AddTransition(0, 0, 3, 0.1), Status::kIndexOutOfRange);
  EXPECT_EQ(m.AddTransition(0, 0, 1, -0.1), Status::kBadProbability);
  EXPECT_EQ(m.SetFeature(0, 0, 0, 1.0), Status::kIndexOutOfRange);
}

TEST(Mdp, ValidationNamesTheRowThatDoesNotSumToOne) {
  SmallMdp m;
  ASSERT_EQ(BuildTwoState(m), Status::kOk);
  ASSERT_EQ(m.Reset(MdpSizes{2, 2, 2, 1}, 0.9), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 0, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 1, 0, 0.5), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 1, 1, 0.4999), Status::kOk);
  MdpDefect defect;
  EXPECT_EQ(ValidateMdp(m.view(), &defect), Status::kRowNotNormalised);
  EXPECT_EQ(defect.state, 1);
  EXPECT_EQ(defect.action, 1);
}

TEST(Mdp, ValidationAcceptsRowsWithinOneMillionthOfOne) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{2, 1, 2, 0}, 0.9), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 0, 0.5), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 1, 0.5000009), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 0, 1, 1.0), Status::kOk);
  EXPECT_EQ(ValidateMdp(m.view()), Status::kOk);
}

TEST(Mdp, ValidationFindsAStateWithoutApplicableAction) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{3, 2, 1, 0}, 0.9), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 1, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 1, 1, 1.0), Status::kOk);
  MdpDefect defect;
  EXPECT_EQ(ValidateMdp(m.view(), &defect), Status::kNoApplicableAction);
  EXPECT_EQ(defect.state, 2);
}

TEST(Mdp, ValidationRejectsABadInitialDistribution) {
  SmallMdp m;
  ASSERT_EQ(BuildTwoState(m), Status::kOk);
  ASSERT_EQ(m.SetInitial(std::vector<double>{0.7, 0.7}), Status::kOk);
  EXPECT_EQ(ValidateMdp(m.view()), Status::kRowNotNormalised);
  ASSERT_EQ(m.SetInitial(std::vector<double>{-0.5, 1.5}), Status::kOk);
  EXPECT_EQ(ValidateMdp(m.view()), Status::kBadProbability);
  EXPECT_EQ(m.SetInitial(std::vector<double>{1.0}), Status::kInvalidArgument);
}

TEST(Mdp, ComputeRewardIsTheWeightedFeatureSum) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{2, 2, 1, 2}, 0.9), Status::kOk);
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 2; ++a) ASSERT_EQ(m.AddTransition(s, a, s, 1.0), Status::kOk);
  }
  ASSERT_EQ(m.SetFeature(0, 1, 0, 1.0), Status::kOk);
  ASSERT_EQ(m.SetFeature(1, 1, 0, 0.5), Status::kOk);
  ASSERT_EQ(m.SetFeature(1, 1, 1, 2.0), Status::kOk);
  std::vector<double> reward(4);
  ASSERT_EQ(ComputeReward(m.view(), std::vector<double>{2.0, -1.0}, reward), Status::kOk);
  EXPECT_EQ(reward, (std::vector<double>{0.0, 2.0, 0.0, -1.0}));
  EXPECT_EQ(ComputeReward(m.view(), std::vector<double>{2.0}, reward), Status::kInvalidArgument);
}

TEST(RandomMdp, GeneratesValidModelsWithTheRequestedShape) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    auto m = std::make_unique<FixedMdp<25, 4, 5, 6>>();
    Rng rng(seed);
    RandomMdpOptions options;
    options.states = 25;
    options.min_successors = 2;
    options.max_successors = 5;
    options.features = 6;
    std::vector<double> weights(6);
    ASSERT_EQ(GenerateRandomMdp(options, rng, *m, weights), Status::kOk);
    ASSERT_EQ(ValidateMdp(m->view()), Status::kOk);
    for (int s = 0; s < 25; ++s) {
      for (int a = 0; a < 4; ++a) {
        EXPECT_GE(m->view().SuccessorCount(s, a), 2);
        EXPECT_LE(m->view().SuccessorCount(s, a), 5);
      }
    }
    for (const double w : weights) {
      EXPECT_GE(w, -1.0);
      EXPECT_LE(w, 1.0);
    }
  }
}

TEST(RandomMdp, SameSeedGivesTheSameModel) {
  auto a = std::make_unique<FixedMdp<6, 4, 3, 4>>();
  auto b = std::make_unique<FixedMdp<6, 4, 3, 4>>();
  std::vector<double> wa(4), wb(4);
  Rng ra(99), rb(99);
  ASSERT_EQ(GenerateRandomMdp({}, ra, *a, wa), Status::kOk);
  ASSERT_EQ(GenerateRandomMdp({}, rb, *b, wb), Status::kOk);
  EXPECT_EQ(wa, wb);
  const MdpView va = a->view(), vb = b->view();
  for (std::size_t i = 0; i < va.probability.size(); ++i) {
    EXPECT_EQ(va.probability[i], vb.probability[i]);
    EXPECT_EQ(va.next[i], vb.next[i]);
  }
}

}  // namespace
}  // namespace irl
