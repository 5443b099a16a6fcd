#include "irl/solvers/value_iteration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "irl/platform/clock.hpp"
#include "test_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::MakeRandomProblem;

using SmallMdp = FixedMdp<3, 2, 2, 1>;

// Two states; action 0 stays, action 1 switches; reward 1 in state 1. Discount 0.9.
// By hand: V(1) = 1 / (1 - 0.9) = 10 (stay), V(0) = 0 + 0.9 * 10 = 9 (switch).
TEST(ValueIteration, SolvesTheHandWorkedTwoStateMdp) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{2, 2, 1, 1}, 0.9), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 0, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 1, 1, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 0, 1, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 1, 0, 1.0), Status::kOk);
  const std::vector<double> reward = {0.0, 0.0, 1.0, 1.0};
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(2));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 2), Status::kOk);
  std::vector<double> v(2);
  std::vector<std::int32_t> pi(2);
  ValueIterationSummary summary;
  ASSERT_EQ(SolveValueIteration(m.view(), reward, {}, w, v, pi, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_NEAR(v[0], 9.0, 1e-8);
  EXPECT_NEAR(v[1], 10.0, 1e-8);
  EXPECT_EQ(pi[0], 1);
  EXPECT_EQ(pi[1], 0);
}

// Three states in a row; "go" (1) moves right with 0.8 and stays with 0.2, "stay" (0) stays.
// State 2 is absorbing with reward 1. Discount 0.9. By hand: V(2) = 10,
// V(1) = 0.9 (0.8 * 10 + 0.2 V(1)) = 7.2 / 0.82, V(0) = 0.72 V(1) / 0.82.
TEST(ValueIteration, SolvesTheHandWorkedStochasticThreeStateChain) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{3, 2, 2, 1}, 0.9), Status::kOk);
  for (int s = 0; s < 2; ++s) {
    ASSERT_EQ(m.AddTransition(s, 0, s, 1.0), Status::kOk);
    ASSERT_EQ(m.AddTransition(s, 1, s + 1, 0.8), Status::kOk);
    ASSERT_EQ(m.AddTransition(s, 1, s, 0.2), Status::kOk);
  }
  ASSERT_EQ(m.AddTransition(2, 0, 2, 1.0), Status::kOk);
  const std::vector<double> reward = {0.0, 0.0, 0.0, 0.0, 1.0, 0.0};  // action 1 not applicable at 2
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(3));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  for (const ValueIterationSweep sweep : {ValueIterationSweep::kJacobi, ValueIterationSweep::kGaussSeidel}) {
    SCOPED_TRACE(sweep == ValueIterationSweep::kJacobi ? "Jacobi" : "Gauss-Seidel");
    ValueIterationOptions options;
    options.sweep = sweep;
    std::vector<double> v(3);
    std::vector<std::int32_t> pi(3);
    ASSERT_EQ(SolveValueIteration(m.view(), reward, options, w, v, pi, nullptr), Status::kOk);
    const double v1 = 7.2 / 0.82;
    EXPECT_NEAR(v[2], 10.0, 1e-8);
    EXPECT_NEAR(v[1], v1, 1e-8);
    EXPECT_NEAR(v[0], 0.72 * v1 / 0.82, 1e-8);
    EXPECT_EQ(pi[0], 1);
    EXPECT_EQ(pi[1], 1);
    EXPECT_EQ(pi[2], 0);
  }
}

TEST(ValueIteration, ResultSatisfiesTheBellmanEquationOnRandomMdps) {
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    ValueIterationOptions vi;
    vi.sweep = seed % 2 == 0 ? ValueIterationSweep::kGaussSeidel : ValueIterationSweep::kJacobi;
    RandomMdpOptions options;
    options.states = 40;
    options.max_successors = 5;
    options.features = 8;
    options.discount = 0.95;
    auto p = MakeRandomProblem(seed, options);
    const MdpView mdp = p.mdp();
    ArenaBuffer buffer(ValueIterationWorkspace::Bytes(40));
    ValueIterationWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, 40), Status::kOk);
    std::vector<double> v(40);
    std::vector<std::int32_t> pi(40);
    ASSERT_EQ(SolveValueIteration(mdp, p.reward, vi, w, v, pi, nullptr), Status::kOk);
    for (int s = 0; s < 40; ++s) {
      double best = -1e300;
      for (int a = 0; a < 4; ++a) {
        double q = p.reward[mdp.Row(s, a)];
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          q += 0.95 * mdp.Probability(s, a, k) * v[static_cast<std::size_t>(mdp.Next(s, a, k))];
        }
        best = std::fmax(best, q);
        if (a == pi[static_cast<std::size_t>(s)]) {
          EXPECT_NEAR(q, v[static_cast<std::size_t>(s)], 1e-9);
        }
      }
      EXPECT_NEAR(best, v[static_cast<std::size_t>(s)], 1e-9);
    }
  }
}

// A chain of 60 states, each moving deterministically to its neighbour towards a terminal end
// whose step pays 1; discount 0.9. By hand V(end) = 1 and a state d steps from it has 0.9^d.
// Jacobi carries the reward one state a sweep, so it needs more than 60 sweeps; Gauss-Seidel's
// sweep against the direction of travel carries it the whole way, and its next sweep sees no
// change. Run both ways round, the chain checks that the sweeps alternate their direction: a
// sweep always in index order would need 60 for the chain that flows towards index 59.
TEST(ValueIteration, GaussSeidelCarriesARewardAlongAChainInOneSweepEachWay) {
  constexpr int kStates = 60;
  for (const bool towards_last : {true, false}) {
    SCOPED_TRACE(towards_last ? "towards the last state" : "towards state 0");
    FixedMdp<kStates, 1, 1, 1> m;
    ASSERT_EQ(m.Reset(MdpSizes{kStates, 1, 1, 1}, 0.9), Status::kOk);
    const int end = towards_last ? kStates - 1 : 0;
    std::vector<double> reward(kStates, 0.0);
    reward[static_cast<std::size_t>(end)] = 1.0;
    for (int s = 0; s < kStates; ++s) {
      if (s != end) {
        ASSERT_EQ(m.AddTransition(s, 0, towards_last ? s + 1 : s - 1, 1.0), Status::kOk);
      }
    }
    ASSERT_EQ(m.SetTerminal(end), Status::kOk);
    ArenaBuffer buffer(ValueIterationWorkspace::Bytes(kStates));
    ValueIterationWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, kStates), Status::kOk);
    std::vector<double> jacobi(kStates), gauss_seidel(kStates);
    ValueIterationOptions options;
    ValueIterationSummary js, gs;
    ASSERT_EQ(SolveValueIteration(m.view(), reward, options, w, jacobi, {}, &js), Status::kOk);
    options.sweep = ValueIterationSweep::kGaussSeidel;
    ASSERT_EQ(SolveValueIteration(m.view(), reward, options, w, gauss_seidel, {}, &gs), Status::kOk);
    EXPECT_EQ(js.termination, Termination::kConverged);
    EXPECT_EQ(gs.termination, Termination::kConverged);
    EXPECT_GT(js.iterations, kStates);
    EXPECT_LE(gs.iterations, 3);
    for (int s = 0; s < kStates; ++s) {
      const double expected = std::pow(0.9, std::abs(end - s));
      EXPECT_NEAR(jacobi[static_cast<std::size_t>(s)], expected, 1e-8) << "state " << s;
      EXPECT_NEAR(gauss_seidel[static_cast<std::size_t>(s)], expected, 1e-8) << "state " << s;
    }
  }
}

TEST(ValueIteration, StopsAtTheIterationLimitAndAtTheDeadline) {
  auto p = MakeRandomProblem(3);
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(6));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 6), Status::kOk);
  std::vector<double> v(6);
  ValueIterationOptions options;
  options.max_iterations = 3;
  ValueIterationSummary summary;
  ASSERT_EQ(SolveValueIteration(p.mdp(), p.reward, options, w, v, {}, &summary), Status::kOk);
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_EQ(summary.termination, Termination::kIterationLimit);
  options.max_iterations = 1000000;
  options.deadline = platform::DeadlineAfterSeconds(0.0);
  ASSERT_EQ(SolveValueIteration(p.mdp(), p.reward, options, w, v, {}, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 0);
}

TEST(ValueIteration, RejectsBadArguments) {
  auto p = MakeRandomProblem(4);
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(6));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 6), Status::kOk);
  std::vector<double> v(5);
  EXPECT_EQ(SolveValueIteration(p.mdp(), p.reward, {}, w, v, {}, nullptr), Status::kInvalidArgument);
  v.resize(6);
  ValueIterationOptions bad;
  bad.max_iterations = 0;
  EXPECT_EQ(SolveValueIteration(p.mdp(), p.reward, bad, w, v, {}, nullptr), Status::kInvalidOptions);
  ValueIterationOptions unknown_sweep;
  unknown_sweep.sweep = static_cast<ValueIterationSweep>(7);
  EXPECT_EQ(SolveValueIteration(p.mdp(), p.reward, unknown_sweep, w, v, {}, nullptr), Status::kInvalidOptions);
  ValueIterationWorkspace empty;
  EXPECT_EQ(SolveValueIteration(p.mdp(), p.reward, {}, empty, v, {}, nullptr), Status::kInvalidArgument);
}

// Finite horizon on the two-state MDP, discount 1: with h steps to go from state 0 the best is
// to switch at once and then stay, collecting h - 1; from state 1, h.
TEST(FiniteHorizonValueIteration, CollectsTheHandCountedRewards) {
  SmallMdp m;
  ASSERT_EQ(m.Reset(MdpSizes{2, 2, 1, 1}, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 0, 0, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(0, 1, 1, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 0, 1, 1.0), Status::kOk);
  ASSERT_EQ(m.AddTransition(1, 1, 0, 1.0), Status::kOk);
  const std::vector<double> reward = {0.0, 0.0, 1.0, 1.0};
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(2));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 2), Status::kOk);
  const int horizon = 5;
  std::vector<double> v(2);
  std::vector<std::int32_t> pi(2 * horizon);
  ASSERT_EQ(SolveFiniteHorizonValueIteration(m.view(), reward, horizon, w, v, pi), Status::kOk);
  EXPECT_DOUBLE_EQ(v[0], 4.0);
  EXPECT_DOUBLE_EQ(v[1], 5.0);
  for (int t = 0; t < horizon - 1; ++t) EXPECT_EQ(pi[static_cast<std::size_t>(2 * t)], 1) << t;
  // With one step to go, state 0 is indifferent (reward 0 either way): the first action is taken.
  EXPECT_EQ(pi[2 * (horizon - 1)], 0);
}

}  // namespace
}  // namespace irl
