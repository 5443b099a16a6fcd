#include "irl/learning/optimizers.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "test_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;

TEST(NelderMead, FindsTheRosenbrockMinimum) {
  ArenaBuffer buffer(NelderMeadWorkspace::Bytes(2));
  NelderMeadWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 2), Status::kOk);
  auto rosenbrock = [](std::span<const double> x, double* value, std::span<double>) {
    const double a = 1.0 - x[0], b = x[1] - x[0] * x[0];
    *value = a * a + 100.0 * b * b;
    return Status::kOk;
  };
  std::vector<double> x = {-1.2, 1.0};
  NelderMeadOptions options;
  options.max_evaluations = 5000;
  options.value_tolerance = 1e-14;
  options.point_tolerance = 1e-8;
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeNelderMead(rosenbrock, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_NEAR(x[0], 1.0, 1e-5);
  EXPECT_NEAR(x[1], 1.0, 1e-5);
  EXPECT_LT(summary.best_value, 1e-10);
}

TEST(NelderMead, StopsAtTheEvaluationLimit) {
  ArenaBuffer buffer(NelderMeadWorkspace::Bytes(3));
  NelderMeadWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  int calls = 0;
  auto bowl = [&](std::span<const double> x, double* value, std::span<double>) {
    ++calls;
    *value = x[0] * x[0] + 2 * x[1] * x[1] + 3 * x[2] * x[2];
    return Status::kOk;
  };
  std::vector<double> x = {1.0, 1.0, 1.0};
  NelderMeadOptions options;
  options.max_evaluations = 30;
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeNelderMead(bowl, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kIterationLimit);
  EXPECT_EQ(calls, summary.evaluations);
  EXPECT_LE(summary.evaluations, 30 + 3);  // the last iteration may shrink all vertices
  EXPECT_LT(summary.best_value, 6.0);
}

TEST(Aeg, MinimisesAConvexQuadraticWithSignedSolution) {
  ArenaBuffer buffer(AegWorkspace::Bytes(3));
  AegWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  const double target[3] = {0.7, -1.3, 0.0};
  auto quadratic = [&](std::span<const double> x, double* value, std::span<double> g) {
    *value = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const double d = x[i] - target[i];
      *value += 0.5 * d * d;
      g[i] = d;
    }
    return Status::kOk;
  };
  std::vector<double> x(3, 0.0);
  AegOptions options;
  options.max_iterations = 5000;
  options.gradient_tolerance = 1e-8;
  options.value_tolerance = 0.0;  // converge on the gradient alone
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeAeg(quadratic, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(x[i], target[i], 1e-7);
}

TEST(Lbfgs, FindsTheRosenbrockMinimumWithItsGradient) {
  ArenaBuffer buffer(LbfgsWorkspace::Bytes(2, 5));
  LbfgsWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 2, 5), Status::kOk);
  auto rosenbrock = [](std::span<const double> x, double* value, std::span<double> g) {
    const double a = 1.0 - x[0], b = x[1] - x[0] * x[0];
    *value = a * a + 100.0 * b * b;
    g[0] = -2.0 * a - 400.0 * x[0] * b;
    g[1] = 200.0 * b;
    return Status::kOk;
  };
  std::vector<double> x = {-1.2, 1.0};
  LbfgsOptions options;
  options.memory = 5;
  options.gradient_tolerance = 1e-9;
  options.function_tolerance = 0.0;
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeLbfgs(rosenbrock, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_LE(summary.gradient_norm, 1e-9);
  EXPECT_NEAR(x[0], 1.0, 1e-8);
  EXPECT_NEAR(x[1], 1.0, 1e-8);
  // Nelder-Mead above needs hundreds of evaluations for 1e-5; a quasi-Newton method far fewer.
  EXPECT_LT(summary.evaluations, 150);
}

TEST(Lbfgs, SolvesAnIllConditionedQuadraticAndHonoursTheBound) {
  // f(x) = 1/2 sum_i c_i (x_i - t_i)^2 with curvatures 1 to 1e4; the last target lies beyond
  // the bound of 10.
  constexpr std::size_t kN = 5;
  ArenaBuffer buffer(LbfgsWorkspace::Bytes(kN, 8));
  LbfgsWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, kN, 8), Status::kOk);
  const double c[kN] = {1.0, 10.0, 1e3, 1e4, 1.0};
  const double target[kN] = {0.7, -1.3, 2.0, -0.25, 12.0};
  auto quadratic = [&](std::span<const double> x, double* value, std::span<double> g) {
    *value = 0.0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double d = x[i] - target[i];
      *value += 0.5 * c[i] * d * d;
      g[i] = c[i] * d;
    }
    return Status::kOk;
  };
  std::vector<double> x(kN, 0.0);
  LbfgsOptions options;
  options.max_magnitude = 10.0;
  options.function_tolerance = 0.0;
  options.gradient_tolerance = 1e-7;
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeLbfgs(quadratic, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_LE(summary.gradient_norm, 1e-7);  // the norm leaves out the held coordinate
  for (std::size_t i = 0; i + 1 < kN; ++i) EXPECT_NEAR(x[i], target[i], 1e-7) << i;
  EXPECT_EQ(x[kN - 1], 10.0);  // held at the bound, where its gradient component cannot vanish
  EXPECT_NEAR(summary.best_value, 0.5 * 2.0 * 2.0, 1e-12);
}

TEST(Lbfgs, RejectsAMemoryBeyondTheWorkspace) {
  ArenaBuffer buffer(LbfgsWorkspace::Bytes(2, 3));
  LbfgsWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 2, 3), Status::kOk);
  auto f = [](std::span<const double> x, double* value, std::span<double> g) {
    *value = x[0] * x[0] + x[1] * x[1];
    g[0] = 2.0 * x[0];
    g[1] = 2.0 * x[1];
    return Status::kOk;
  };
  std::vector<double> x = {1.0, 1.0};
  LbfgsOptions options;
  options.memory = 4;
  EXPECT_EQ(MinimizeLbfgs(f, options, w, x, nullptr), Status::kCapacityExceeded);
  options.memory = 0;
  EXPECT_EQ(MinimizeLbfgs(f, options, w, x, nullptr), Status::kInvalidOptions);
}

}  // namespace
}  // namespace irl
