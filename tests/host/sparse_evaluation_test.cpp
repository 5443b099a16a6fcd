// Policy evaluation three ways: the core's dense elimination, the core's Gauss-Seidel on the
// sparse table, and Eigen's BiCGSTAB on the sparse system (irl/host/sparse_evaluation.hpp).
// They share no code beyond the MDP, so agreement is a check on each.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "irl/domains/domains.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/sparse_evaluation.hpp"
#include "irl/irl.hpp"

namespace irl::host {
namespace {

std::vector<double> Evaluate(const MdpView& mdp, std::span<const double> reward, std::span<const double> policy,
                             PolicyEvaluationMethod method, int* sweeps = nullptr) {
  std::vector<std::byte> memory(PolicyEvaluationWorkspace::Bytes(mdp.num_states(), method) + 64);
  Arena arena(memory.data(), memory.size());
  PolicyEvaluationWorkspace w;
  EXPECT_EQ(w.Create(arena, mdp.num_states(), method), Status::kOk);
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
  EXPECT_EQ(EvaluatePolicy(mdp, reward, policy, w, v), Status::kOk);
  EXPECT_EQ(w.termination, Termination::kConverged);
  if (sweeps != nullptr) *sweeps = w.sweeps;
  return v;
}

TEST(SparseEvaluation, DenseGaussSeidelAndEigenAgreeOnRandomMdps) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    for (const double discount : {0.5, 0.9, 0.99}) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << ", discount " << discount);
      HostMdp mdp(MdpSizes{30, 4, 5, 6});
      std::vector<double> weights(6);
      Rng rng(seed);
      RandomMdpOptions options;
      options.states = 30;
      options.actions = 4;
      options.max_successors = 5;
      options.features = 6;
      options.discount = discount;
      ASSERT_EQ(GenerateRandomMdp(options, rng, mdp, weights), Status::kOk);
      const MdpView view = mdp.view();
      std::vector<double> reward(view.sizes.rows());
      ASSERT_EQ(ComputeReward(view, weights, reward), Status::kOk);
      // A soft policy that differs across actions: pi(a | s) proportional to a + 1 + s % 3.
      std::vector<double> policy(view.sizes.rows(), 0.0);
      for (std::int32_t s = 0; s < 30; ++s) {
        double total = 0.0;
        for (std::int32_t a = 0; a < 4; ++a) total += a + 1.0 + s % 3;
        for (std::int32_t a = 0; a < 4; ++a) policy[view.Row(s, a)] = (a + 1.0 + s % 3) / total;
      }
      const std::vector<double> dense = Evaluate(view, reward, policy, PolicyEvaluationMethod::kDense);
      int sweeps = 0;
      const std::vector<double> iterative = Evaluate(view, reward, policy, PolicyEvaluationMethod::kIterative, &sweeps);
      std::vector<double> eigen(30);
      SparseEvaluationSummary summary;
      ASSERT_EQ(EvaluatePolicySparse(view, reward, policy, eigen, {}, &summary), Status::kOk);
      EXPECT_EQ(summary.termination, Termination::kConverged);
      double scale = 0.0;
      for (const double v : dense) scale = std::max(scale, std::fabs(v));
      ASSERT_GT(scale, 0.1);
      for (std::size_t s = 0; s < 30; ++s) {
        // The stopping bound: 1e-10 relative to the largest |V| (and at least 1e-10).
        EXPECT_NEAR(iterative[s], dense[s], 1e-10 * std::max(1.0, scale) + 1e-12) << "state " << s;
        EXPECT_NEAR(eigen[s], dense[s], 1e-9 * scale) << "state " << s;
      }
      // Gauss-Seidel is a discount-contraction: it needs more sweeps the closer discount is to 1.
      EXPECT_GT(sweeps, 1);
    }
  }
}

// 100,000 states on a ring: action a moves a + 1 cells on with probability 0.7 and stays or
// moves back one otherwise; reward 1 in every state-action, so V = 1 / (1 - discount) exactly
// wherever the policy goes, and a reward of s mod 7 gives values both solvers must agree on.
TEST(SparseEvaluation, AHundredThousandStatesAreEvaluatedOnTheSparseTable) {
  constexpr std::int32_t kStates = 100'000;
  constexpr double kDiscount = 0.9;
  HostMdp mdp(MdpSizes{kStates, 3, 3, 1});
  ASSERT_EQ(mdp.Reset(MdpSizes{kStates, 3, 3, 1}, kDiscount), Status::kOk);
  for (std::int32_t s = 0; s < kStates; ++s) {
    for (std::int32_t a = 0; a < 3; ++a) {
      ASSERT_EQ(mdp.AddTransition(s, a, (s + a + 1) % kStates, 0.7), Status::kOk);
      ASSERT_EQ(mdp.AddTransition(s, a, s, 0.2), Status::kOk);
      ASSERT_EQ(mdp.AddTransition(s, a, (s + kStates - 1) % kStates, 0.1), Status::kOk);
      ASSERT_EQ(mdp.SetFeature(s, a, 0, 1.0), Status::kOk);
    }
  }
  const MdpView view = mdp.view();
  ASSERT_EQ(ValidateMdp(view), Status::kOk);
  std::vector<std::int32_t> policy(kStates);
  for (std::int32_t s = 0; s < kStates; ++s) policy[static_cast<std::size_t>(s)] = s % 3;
  std::vector<double> ones(view.sizes.rows(), 1.0);
  std::vector<double> stochastic(view.sizes.rows());
  ASSERT_EQ(DeterministicToStochastic(view, policy, stochastic), Status::kOk);

  const std::vector<double> iterative = Evaluate(view, ones, stochastic, PolicyEvaluationMethod::kIterative);
  std::vector<double> eigen(kStates);
  ASSERT_EQ(EvaluatePolicySparse(view, ones, std::span<const std::int32_t>(policy), eigen), Status::kOk);
  for (std::size_t s = 0; s < static_cast<std::size_t>(kStates); s += 997) {
    EXPECT_NEAR(iterative[s], 10.0, 1e-9);
    EXPECT_NEAR(eigen[s], 10.0, 1e-9);
  }

  std::vector<double> varied(view.sizes.rows());
  for (std::int32_t s = 0; s < kStates; ++s) {
    for (std::int32_t a = 0; a < 3; ++a) varied[view.Row(s, a)] = static_cast<double>(s % 7) - 3.0 * a;
  }
  const std::vector<double> v1 = Evaluate(view, varied, stochastic, PolicyEvaluationMethod::kIterative);
  ASSERT_EQ(EvaluatePolicySparse(view, varied, std::span<const std::int32_t>(policy), eigen), Status::kOk);
  double largest = 0.0;
  for (std::size_t s = 0; s < static_cast<std::size_t>(kStates); ++s) largest = std::max(largest, std::fabs(v1[s] - eigen[s]));
  EXPECT_LT(largest, 1e-8);
  // Not a constant: the states' values differ by more than the tolerance.
  EXPECT_GT(std::fabs(v1[0] - v1[3]), 0.1);
}

// A terminal state and an action applicable in one state only, by hand: discount 0.5; action 0
// moves 0 -> 1 -> 2, action 1 exists only in state 1 and stays there; state 2 is terminal.
// R(0, 0) = 1, R(1, 0) = 2, R(1, 1) = 5, R(2, .) = 3; pi(. | 1) = (1/2, 1/2). Then V(2) = 3,
// V(1) = (2 + 1.5) / 2 + (5 + V(1) / 2) / 2, so V(1) = 17 / 3, and V(0) = 1 + V(1) / 2 = 23 / 6.
TEST(SparseEvaluation, TerminalStatesAndInapplicableActionsByHand) {
  HostMdp mdp(MdpSizes{3, 2, 1, 1});
  ASSERT_EQ(mdp.Reset(MdpSizes{3, 2, 1, 1}, 0.5), Status::kOk);
  ASSERT_EQ(mdp.AddTransition(0, 0, 1, 1.0), Status::kOk);
  ASSERT_EQ(mdp.AddTransition(1, 0, 2, 1.0), Status::kOk);
  ASSERT_EQ(mdp.AddTransition(1, 1, 1, 1.0), Status::kOk);
  ASSERT_EQ(mdp.SetTerminal(2), Status::kOk);
  const MdpView view = mdp.view();
  ASSERT_EQ(ValidateMdp(view), Status::kOk);
  ASSERT_FALSE(view.IsApplicable(0, 1));
  std::vector<double> reward(6, 0.0);
  reward[view.Row(0, 0)] = 1.0;
  reward[view.Row(1, 0)] = 2.0;
  reward[view.Row(1, 1)] = 5.0;
  reward[view.Row(2, 0)] = reward[view.Row(2, 1)] = 3.0;
  std::vector<double> policy(6, 0.0);
  policy[view.Row(0, 0)] = 1.0;
  policy[view.Row(1, 0)] = policy[view.Row(1, 1)] = 0.5;
  policy[view.Row(2, 0)] = 1.0;
  const std::vector<double> expected = {23.0 / 6.0, 17.0 / 3.0, 3.0};
  const std::vector<double> dense = Evaluate(view, reward, policy, PolicyEvaluationMethod::kDense);
  const std::vector<double> iterative = Evaluate(view, reward, policy, PolicyEvaluationMethod::kIterative);
  std::vector<double> eigen(3);
  SparseEvaluationSummary summary;
  ASSERT_EQ(EvaluatePolicySparse(view, reward, policy, eigen, {}, &summary), Status::kOk);
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_NEAR(dense[s], expected[s], 1e-12) << "state " << s;
    EXPECT_NEAR(iterative[s], expected[s], 1e-9) << "state " << s;
    EXPECT_NEAR(eigen[s], expected[s], 1e-9) << "state " << s;
  }
}

TEST(SparseEvaluation, RefusesADiscountOfOneAndABadPolicy) {
  HostMdp mdp(MdpSizes{2, 1, 1, 1});
  ASSERT_EQ(mdp.Reset(MdpSizes{2, 1, 1, 1}, 1.0), Status::kOk);
  ASSERT_EQ(mdp.AddTransition(0, 0, 1, 1.0), Status::kOk);
  ASSERT_EQ(mdp.AddTransition(1, 0, 0, 1.0), Status::kOk);
  std::vector<double> reward(2, 1.0), values(2);
  const std::vector<std::int32_t> policy = {0, 0};
  EXPECT_EQ(EvaluatePolicySparse(mdp.view(), reward, std::span<const std::int32_t>(policy), values),
            Status::kInvalidArgument);
  const std::vector<std::int32_t> bad = {0, 3};
  EXPECT_EQ(EvaluatePolicySparse(mdp.view(), reward, std::span<const std::int32_t>(bad), values),
            Status::kIndexOutOfRange);
}

}  // namespace
}  // namespace irl::host
