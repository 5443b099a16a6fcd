// Stress tests of the transition learners (dynamics/*.hpp): feature programs with success rates
// of 1 - 1e-12, at and below the lower bound 0.5, and 0, with a million attempts; DBN_EM on
// near-deterministic and near-uniform candidate rows with every state hidden, one trajectory of
// one step, and trajectories longer than its workspace.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "dynamics_test_support.hpp"
#include "irl/dynamics/dynamics.hpp"
#include "stress_support.hpp"

namespace irl::stress {
namespace {

constexpr int kFeatures = 6;

/// Constraints at the edges of the rate range, a million attempts each.
std::vector<FeatureConstraint> EdgeConstraints() {
  const double n = 1e6;
  return {
      FeatureConstraint{FeatureBit(0), n * (1.0 - kTiny), n},                 // q = 1 - 1e-12
      FeatureConstraint{FeatureBit(1) | FeatureBit(2), 0.25 * n, n},          // q = 0.25 = 0.5^2
      FeatureConstraint{FeatureBit(3), 0.5 * n, n},                           // q at the bound
      FeatureConstraint{FeatureBit(4), 0.1 * n, n},                           // q below the bound
      FeatureConstraint{FeatureBit(4) | FeatureBit(5), 0.0, n},               // q = 0
      FeatureConstraint{FeatureBit(0) | FeatureBit(5), n * (1.0 - 1e-9), n},  // nearly forced pair
  };
}

void ExpectProbabilitiesInTheBox(const std::vector<double>& p, double lower) {
  for (std::size_t f = 0; f < p.size(); ++f) {
    EXPECT_TRUE(std::isfinite(p[f])) << f;
    EXPECT_GE(p[f], lower) << f;
    EXPECT_LE(p[f], 1.0) << f;
  }
}

TEST(StressedFeatureSolvers, ExactSolverStaysInsideTheBoundsAtTheEdgesOfTheRateRange) {
  dynamics_testing::ArenaBuffer buffer(ExactFeatureSolverWorkspace::Bytes(kFeatures, 8));
  ExactFeatureSolverWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, kFeatures, 8), Status::kOk);
  const std::vector<FeatureConstraint> c = EdgeConstraints();
  for (const bool weighted : {false, true}) {
    SCOPED_TRACE(::testing::Message() << "weight_by_attempts " << weighted);
    ExactFeatureSolverOptions options;
    options.weight_by_attempts = weighted;
    std::vector<double> p(kFeatures, -1.0);
    FeatureProbabilitySummary summary;
    ASSERT_EQ(SolveFeatureProbabilitiesExact(c, kFeatures, options, w, p, &summary), Status::kOk);
    ExpectProbabilitiesInTheBox(p, options.lower_bound);
    EXPECT_TRUE(std::isfinite(summary.objective));
    EXPECT_TRUE(std::isfinite(summary.constraint_residual));
    EXPECT_EQ(summary.free_features, kFeatures);
    // The rate 1 - 1e-12 is matched to within the constraint tolerance.
    EXPECT_NEAR(p[0], 1.0, 1e-6);
  }
  // Successes above attempts are a bad probability.
  std::vector<FeatureConstraint> bad = {FeatureConstraint{FeatureBit(0), 2.0, 1.0}};
  std::vector<double> p(kFeatures);
  EXPECT_EQ(SolveFeatureProbabilitiesExact(bad, kFeatures, ExactFeatureSolverOptions{}, w, p, nullptr),
            Status::kBadProbability);
}

TEST(StressedFeatureSolvers, BernsteinSolverStaysInsideTheBoundsAtTheEdgesOfTheRateRange) {
  dynamics_testing::ArenaBuffer buffer(BernsteinFeatureSolverWorkspace::Bytes(kFeatures, 8));
  BernsteinFeatureSolverWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, kFeatures, 8), Status::kOk);
  const std::vector<FeatureConstraint> c = EdgeConstraints();
  for (const bool weighted : {false, true}) {
    SCOPED_TRACE(::testing::Message() << "weight_by_attempts " << weighted);
    BernsteinFeatureSolverOptions options;
    options.weight_by_attempts = weighted;
    std::vector<double> p(kFeatures, -1.0);
    FeatureProbabilitySummary summary;
    ASSERT_EQ(SolveFeatureProbabilitiesBernstein(c, kFeatures, options, w, p, &summary), Status::kOk);
    ExpectProbabilitiesInTheBox(p, 0.5);
    EXPECT_TRUE(std::isfinite(summary.objective));
    EXPECT_TRUE(std::isfinite(summary.constraint_residual));
  }
  std::vector<FeatureConstraint> bad = {FeatureConstraint{FeatureBit(0), 2.0, 1.0}};
  std::vector<double> p(kFeatures);
  EXPECT_EQ(SolveFeatureProbabilitiesBernstein(bad, kFeatures, BernsteinFeatureSolverOptions{}, w, p, nullptr),
            Status::kBadProbability);
}

class StressedDbnEm : public ::testing::TestWithParam<Transitions> {};

TEST_P(StressedDbnEm, LearnsDistributionsFromFullyHiddenAndOneStepTrajectories) {
  StressSpec spec;
  spec.transitions = GetParam();
  spec.states = 8;
  const RandomProblem p = MakeStressProblem(3, spec);
  const MdpView candidates = p.mdp();
  constexpr int kLength = 40;
  auto set = SampleUniform(candidates, 6, kLength, 33);
  ASSERT_EQ(set->size(), 6);
  HideEvery(*set, 2, 1);
  dynamics_testing::ArenaBuffer buffer(DbnEmWorkspace::Bytes(candidates.sizes, kLength));
  DbnEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, candidates.sizes, kLength), Status::kOk);
  std::vector<double> learned(candidates.sizes.slots());
  auto expect_rows_are_distributions = [&]() {
    EXPECT_EQ(FirstNonFinite(learned), -1);
    for (std::int32_t s = 0; s < candidates.num_states(); ++s) {
      for (std::int32_t a = 0; a < candidates.num_actions(); ++a) {
        if (!candidates.IsApplicable(s, a)) continue;
        double total = 0.0;
        for (int k = 0; k < candidates.SuccessorCount(s, a); ++k) {
          const double x = learned[candidates.Row(s, a) * 5 + static_cast<std::size_t>(k)];
          EXPECT_GE(x, 0.0);
          total += x;
        }
        EXPECT_NEAR(total, 1.0, 1e-9) << s << " " << a;
      }
    }
  };
  for (const bool from_given : {false, true}) {
    SCOPED_TRACE(::testing::Message() << "start_from_given " << from_given);
    DbnEmOptions options;
    options.start_from_given = from_given;
    options.max_iterations = 50;
    DbnEmSummary summary;
    ASSERT_EQ(LearnTransitionsDbnEm(candidates, *set, {}, {}, options, w, learned, &summary), Status::kOk);
    EXPECT_TRUE(std::isfinite(summary.log_likelihood));
    EXPECT_EQ(summary.skipped_trajectories, 0);
    expect_rows_are_distributions();
  }
  HideEverything(*set);
  DbnEmSummary summary;
  ASSERT_EQ(LearnTransitionsDbnEm(candidates, *set, {}, {}, DbnEmOptions{}, w, learned, &summary), Status::kOk);
  expect_rows_are_distributions();
  // Every step hidden and any state possible: the observations have probability 1.
  EXPECT_NEAR(summary.log_likelihood, 0.0, 1e-9);

  Demonstrations one;
  ASSERT_EQ(one.Begin(), Status::kOk);
  ASSERT_EQ(one.Append(Step{1, 0}), Status::kOk);
  ASSERT_EQ(LearnTransitionsDbnEm(candidates, one, {}, {}, DbnEmOptions{}, w, learned, &summary), Status::kOk);
  expect_rows_are_distributions();
  // A single step shows no transition: the table stays uniform over each row's candidates.
  EXPECT_EQ(learned[candidates.Row(1, 0) * 5], 1.0 / candidates.SuccessorCount(1, 0));

  auto longer = SampleUniform(candidates, 1, kLength + 1, 34);
  EXPECT_EQ(LearnTransitionsDbnEm(candidates, *longer, {}, {}, DbnEmOptions{}, w, learned, nullptr),
            Status::kCapacityExceeded);
}

INSTANTIATE_TEST_SUITE_P(NearDeterministicAndNearUniform, StressedDbnEm,
                         ::testing::Values(Transitions::kNearDeterministic, Transitions::kNearUniform));

}  // namespace
}  // namespace irl::stress
