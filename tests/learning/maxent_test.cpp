#include "irl/learning/maxent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "learning_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::MakeRandomProblem;
using testing::SampleExpert;

struct Fixture {
  testing::RandomProblem problem;
  std::unique_ptr<testing::Demonstrations> demos;
  std::vector<std::int32_t> expert_policy;
  ArenaBuffer buffer{1 << 20};
  DemonstrationStatistics stats;
  MaxEntWorkspace workspace;
};

std::unique_ptr<Fixture> MakeFixture(std::uint64_t seed, int count, int length) {
  auto f = std::make_unique<Fixture>();
  f->problem = MakeRandomProblem(seed);
  f->demos = SampleExpert(f->problem, count, length, seed + 1000, &f->expert_policy);
  const MdpView mdp = f->problem.mdp();
  if (f->stats.Create(f->buffer.arena, mdp.sizes, 200) != Status::kOk) return nullptr;
  if (f->workspace.Create(f->buffer.arena, mdp.sizes, 200) != Status::kOk) return nullptr;
  if (ComputeDemonstrationStatistics(mdp, *f->demos, HiddenSteps::kRequireComplete, 1.0, f->stats) != Status::kOk) {
    return nullptr;
  }
  return f;
}

TEST(MaxEntDual, GradientMatchesFiniteDifferencesOfTheDual) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto f = MakeFixture(seed, 20, 10);
    ASSERT_NE(f, nullptr);
    const MdpView mdp = f->problem.mdp();
    std::vector<double> theta = {0.3, -0.7, 0.2, 1.1};
    std::vector<double> gradient(4);
    double dual = 0.0;
    ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 1.0, theta, f->workspace, &dual, gradient), Status::kOk);
    for (std::size_t k = 0; k < 4; ++k) {
      const double h = 1e-5;
      std::vector<double> up(theta), down(theta);
      up[k] += h;
      down[k] -= h;
      double dual_up = 0.0, dual_down = 0.0;
      ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 1.0, up, f->workspace, &dual_up, {}), Status::kOk);
      ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 1.0, down, f->workspace, &dual_down, {}), Status::kOk);
      EXPECT_NEAR(gradient[k], (dual_up - dual_down) / (2 * h), 1e-6) << "feature " << k;
    }
  }
}

TEST(MaxEntDual, DiscountedGradientMatchesFiniteDifferences) {
  auto f = MakeFixture(9, 20, 10);
  ASSERT_NE(f, nullptr);
  const MdpView mdp = f->problem.mdp();
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *f->demos, HiddenSteps::kRequireComplete, 0.9, f->stats),
            Status::kOk);
  std::vector<double> theta = {-0.4, 0.5, 0.9, -0.1};
  std::vector<double> gradient(4);
  double dual = 0.0;
  ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 0.9, theta, f->workspace, &dual, gradient), Status::kOk);
  for (std::size_t k = 0; k < 4; ++k) {
    std::vector<double> up(theta), down(theta);
    up[k] += 1e-5;
    down[k] -= 1e-5;
    double a = 0.0, b = 0.0;
    ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 0.9, up, f->workspace, &a, {}), Status::kOk);
    ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 0.9, down, f->workspace, &b, {}), Status::kOk);
    EXPECT_NEAR(gradient[k], (a - b) / 2e-5, 1e-6) << "feature " << k;
  }
}

class MaxEntOptimizers : public ::testing::TestWithParam<MaxEntOptimizer> {};

TEST_P(MaxEntOptimizers, MatchTheExpertsFeatureCountsAndRecoverItsBehaviour) {
  int good = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto f = MakeFixture(seed, 100, 10);
    ASSERT_NE(f, nullptr);
    const MdpView mdp = f->problem.mdp();
    std::vector<double> theta(4, 0.0);
    std::vector<double> g0(4);
    double dual0 = 0.0;
    ASSERT_EQ(EvaluateMaxEntDual(mdp, f->stats, 1.0, theta, f->workspace, &dual0, g0), Status::kOk);
    double norm0 = 0.0;
    for (const double g : g0) norm0 = std::fmax(norm0, std::fabs(g) / 10.0);
    MaxEntOptions options;
    options.method = GetParam();
    options.optimizer.max_iterations = 3000;
    options.optimizer.gradient_tolerance = 1e-4;
    OptimizerSummary summary;
    ASSERT_EQ(SolveMaxEnt(mdp, f->stats, options, f->workspace, theta, &summary), Status::kOk);
    // The dual decreases and the per-step feature mismatch shrinks. (A deterministic expert's
    // dual has its infimum at infinite weights, so the gradient only tends to zero.)
    EXPECT_LT(summary.best_value, dual0 / 10.0);
    EXPECT_LT(summary.gradient_norm, 0.25 * norm0) << summary.iterations << " iterations";
    // The learned reward's optimal policy, scored under the true reward.
    std::vector<double> reward(mdp.sizes.rows());
    ASSERT_EQ(ComputeReward(mdp, theta, reward), Status::kOk);
    ArenaBuffer buffer(ValueIterationWorkspace::Bytes(6) + MetricsWorkspace::Bytes(6, 4));
    ValueIterationWorkspace vw;
    MetricsWorkspace mw;
    ASSERT_EQ(vw.Create(buffer.arena, 6), Status::kOk);
    ASSERT_EQ(mw.Create(buffer.arena, 6, 4), Status::kOk);
    std::vector<double> v(6);
    std::vector<std::int32_t> learned(6);
    ASSERT_EQ(SolveValueIteration(mdp, reward, {}, vw, v, learned, nullptr), Status::kOk);
    LearningMetrics m;
    ASSERT_EQ(EvaluateLearnedPolicy(mdp, f->problem.reward, std::span<const std::int32_t>(learned), mw, &m),
              Status::kOk);
    good += m.lba >= 5.0 / 6.0 ? 1 : 0;
  }
  EXPECT_GE(good, 8);
}

INSTANTIATE_TEST_SUITE_P(AegAndLbfgs, MaxEntOptimizers,
                         ::testing::Values(MaxEntOptimizer::kAdaptiveExponentiatedGradient, MaxEntOptimizer::kLbfgs));

}  // namespace
}  // namespace irl
