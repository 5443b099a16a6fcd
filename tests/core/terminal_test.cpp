// Terminal states: an episode ends after one step in them. Hand-worked numbers on a three-state
// chain whose last state is terminal, against the values the same chain gives when that state
// is absorbing instead (so that a solver that ignored the terminal flag would fail).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "irl/irl.hpp"
#include "test_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;

using ChainMdp = FixedMdp<3, 2, 1, 2>;
constexpr double kDiscount = 0.9;

/// States 0 -> 1 -> 2 by action 0 ("right"), action 1 stays. State 2 is terminal (or, with
/// `absorbing`, loops to itself). Feature 0 is 1 at state 2, feature 1 is -1 at states 0 and 1;
/// with weights (10, 1) the reward is 10 at state 2 and -1 elsewhere. The start is state 0.
void BuildChain(ChainMdp& mdp, bool absorbing) {
  ASSERT_EQ(mdp.Reset(MdpSizes{3, 2, 1, 2}, kDiscount), Status::kOk);
  for (std::int32_t s = 0; s < 2; ++s) {
    ASSERT_EQ(mdp.AddTransition(s, 0, s + 1, 1.0), Status::kOk);
    ASSERT_EQ(mdp.AddTransition(s, 1, s, 1.0), Status::kOk);
    for (std::int32_t a = 0; a < 2; ++a) ASSERT_EQ(mdp.SetFeature(s, a, 1, -1.0), Status::kOk);
  }
  for (std::int32_t a = 0; a < 2; ++a) {
    if (absorbing) {
      ASSERT_EQ(mdp.AddTransition(2, a, 2, 1.0), Status::kOk);
    }
    ASSERT_EQ(mdp.SetFeature(2, a, 0, 1.0), Status::kOk);
  }
  if (!absorbing) {
    ASSERT_EQ(mdp.SetTerminal(2), Status::kOk);
  }
  const double initial[3] = {1.0, 0.0, 0.0};
  ASSERT_EQ(mdp.SetInitial(initial), Status::kOk);
  ASSERT_EQ(ValidateMdp(mdp.view()), Status::kOk);
}

std::vector<double> ChainReward(const MdpView& mdp) {
  std::vector<double> reward(mdp.sizes.rows());
  const double weights[2] = {10.0, 1.0};
  EXPECT_EQ(ComputeReward(mdp, weights, reward), Status::kOk);
  return reward;
}

TEST(TerminalState, IsApplicableForEveryActionAndHasNoSuccessorMass) {
  ChainMdp chain;
  BuildChain(chain, false);
  const MdpView mdp = chain.view();
  EXPECT_TRUE(mdp.IsTerminal(2));
  EXPECT_FALSE(mdp.IsTerminal(0));
  EXPECT_FALSE(mdp.IsTerminal(1));
  for (std::int32_t a = 0; a < 2; ++a) {
    EXPECT_TRUE(mdp.IsApplicable(2, a));
    EXPECT_FALSE(mdp.HasTransitions(2, a));
    for (std::int32_t s = 0; s < 3; ++s) EXPECT_EQ(mdp.Transition(2, a, s), 0.0);
  }
  EXPECT_TRUE(mdp.HasTransitions(1, 0));
}

TEST(TerminalState, CannotBeSetOnAStateWithTransitions) {
  ChainMdp chain;
  BuildChain(chain, false);
  EXPECT_EQ(chain.SetTerminal(1), Status::kInvalidArgument);
  EXPECT_EQ(chain.SetTerminal(2), Status::kOk);  // again: nothing changes
  EXPECT_EQ(chain.SetTerminal(3), Status::kIndexOutOfRange);
  EXPECT_EQ(ValidateMdp(chain.view()), Status::kOk);
}

TEST(TerminalState, MixedWithOrdinaryRowsFailsValidation) {
  ChainMdp chain;
  BuildChain(chain, false);
  // A transition added to one action of the terminal state leaves the other as an exit.
  ASSERT_EQ(chain.AddTransition(2, 1, 2, 1.0), Status::kOk);
  MdpDefect defect;
  EXPECT_EQ(ValidateMdp(chain.view(), &defect), Status::kRowNotNormalised);
  EXPECT_EQ(defect.state, 2);
  EXPECT_EQ(defect.action, 1);
}

TEST(TerminalState, ValueIterationCollectsItsRewardOnce) {
  for (const bool absorbing : {false, true}) {
    SCOPED_TRACE(absorbing ? "absorbing" : "terminal");
    ChainMdp chain;
    BuildChain(chain, absorbing);
    const MdpView mdp = chain.view();
    const std::vector<double> reward = ChainReward(mdp);
    ArenaBuffer buffer(ValueIterationWorkspace::Bytes(3));
    ValueIterationWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
    std::vector<double> v(3);
    std::vector<std::int32_t> pi(3);
    ASSERT_EQ(SolveValueIteration(mdp, reward, {}, w, v, pi, nullptr), Status::kOk);
    // Terminal: V(2) = 10, V(1) = -1 + 0.9 * 10, V(0) = -1 + 0.9 * 8. Absorbing: V(2) = 10 / 0.1.
    const double v2 = absorbing ? 100.0 : 10.0;
    EXPECT_NEAR(v[2], v2, 1e-6);
    EXPECT_NEAR(v[1], -1.0 + kDiscount * v2, 1e-6);
    EXPECT_NEAR(v[0], -1.0 + kDiscount * (-1.0 + kDiscount * v2), 1e-6);
    EXPECT_EQ(pi[0], 0);
    EXPECT_EQ(pi[1], 0);
  }
}

TEST(TerminalState, PolicyEvaluationAndVisitationStopThere) {
  ChainMdp chain;
  BuildChain(chain, false);
  const MdpView mdp = chain.view();
  const std::vector<double> reward = ChainReward(mdp);
  const std::vector<std::int32_t> right = {0, 0, 0};
  ArenaBuffer buffer(PolicyEvaluationWorkspace::Bytes(3) + VisitationWorkspace::Bytes(3));
  PolicyEvaluationWorkspace pw;
  VisitationWorkspace vw;
  ASSERT_EQ(pw.Create(buffer.arena, 3), Status::kOk);
  ASSERT_EQ(vw.Create(buffer.arena, 3), Status::kOk);
  std::vector<double> v(3);
  ASSERT_EQ(EvaluatePolicy(mdp, reward, right, pw, v), Status::kOk);
  EXPECT_NEAR(v[2], 10.0, 1e-12);
  EXPECT_NEAR(v[1], 8.0, 1e-12);
  EXPECT_NEAR(v[0], 6.2, 1e-12);
  // Gauss-Seidel on the sparse table gives the same; in state order it needs four sweeps
  // (the 10 reaches state 0 on the third, the fourth changes nothing), so two are too few.
  PolicyEvaluationWorkspace iterative;
  ASSERT_EQ(iterative.Create(buffer.arena, 3, PolicyEvaluationMethod::kIterative), Status::kOk);
  std::vector<double> g(3);
  ASSERT_EQ(EvaluatePolicy(mdp, reward, right, iterative, g), Status::kOk);
  EXPECT_EQ(iterative.termination, Termination::kConverged);
  EXPECT_EQ(iterative.sweeps, 4);
  for (std::size_t s = 0; s < 3; ++s) EXPECT_NEAR(g[s], v[s], 1e-12) << "state " << s;
  iterative.max_sweeps = 2;
  ASSERT_EQ(EvaluatePolicy(mdp, reward, right, iterative, g), Status::kOk);
  EXPECT_EQ(iterative.termination, Termination::kIterationLimit);
  EXPECT_NEAR(g[1], 8.0, 1e-12);
  EXPECT_NEAR(g[0], -1.9, 1e-12);  // not there yet
  iterative.max_sweeps = 0;
  EXPECT_EQ(EvaluatePolicy(mdp, reward, right, iterative, g), Status::kInvalidArgument);
  std::vector<double> stochastic(6), mu(3);
  ASSERT_EQ(DeterministicToStochastic(mdp, right, stochastic), Status::kOk);
  ASSERT_EQ(ComputeDiscountedVisitation(mdp, stochastic, {}, vw, mu, nullptr), Status::kOk);
  // 1, 0.9, 0.81 and nothing after: 2.71 in all, not 1 / (1 - 0.9).
  EXPECT_NEAR(mu[0], 1.0, 1e-12);
  EXPECT_NEAR(mu[1], 0.9, 1e-12);
  EXPECT_NEAR(mu[2], 0.81, 1e-12);
}

TEST(TerminalState, FiniteHorizonSoftValueDoesNotGrowWithTheHorizon) {
  ChainMdp chain;
  BuildChain(chain, false);
  const MdpView mdp = chain.view();
  const std::vector<double> reward = ChainReward(mdp);
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(3, 2));
  SoftValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3, 2), Status::kOk);
  for (const int horizon : {1, 4}) {
    std::vector<double> v(3), pi(6 * static_cast<std::size_t>(horizon));
    ASSERT_EQ(SolveFiniteHorizonSoftValueIteration(mdp, reward, horizon, 1.0, w, v, pi), Status::kOk);
    EXPECT_NEAR(v[2], 10.0 + std::log(2.0), 1e-12) << "horizon " << horizon;  // both actions give 10
  }
}

TEST(TerminalState, SampledEpisodesEndAfterTheirStepThere) {
  ChainMdp chain;
  BuildChain(chain, false);
  const MdpView mdp = chain.view();
  const std::vector<std::int32_t> right = {0, 0, 1};
  std::vector<double> stochastic(6);
  ASSERT_EQ(DeterministicToStochastic(mdp, right, stochastic), Status::kOk);
  ArenaBuffer buffer(SamplingWorkspace::Bytes(mdp.sizes));
  SamplingWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes), Status::kOk);
  ASSERT_EQ(PrepareSampling(mdp, stochastic, {}, w), Status::kOk);
  FixedTrajectories<4, 64> set;
  Rng rng(3);
  ASSERT_EQ(SampleTrajectories(mdp, w, 4, 10, rng, set), Status::kOk);
  ASSERT_EQ(set.size(), 4);
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> steps = set.Trajectory(i);
    ASSERT_EQ(steps.size(), 3u);
    EXPECT_EQ(steps[0], (Step{0, 0}));
    EXPECT_EQ(steps[1], (Step{1, 0}));
    EXPECT_EQ(steps[2], (Step{2, 1}));
  }
  std::vector<double> occupancy(3 * 5);
  ASSERT_EQ(ProjectPolicyBySimulation(mdp, w, 5, 10, rng, occupancy), Status::kOk);
  EXPECT_NEAR(occupancy[2 * 3 + 2], 1.0, 1e-12);  // at the terminal state at step 2
  for (std::size_t t = 3; t < 5; ++t) {
    for (std::size_t s = 0; s < 3; ++s) EXPECT_EQ(occupancy[t * 3 + s], 0.0) << "step " << t;
  }
}

TEST(TerminalState, OnlyEndsATrajectory) {
  ChainMdp chain;
  BuildChain(chain, false);
  const MdpView mdp = chain.view();
  FixedTrajectories<4, 16> set;
  ASSERT_EQ(set.Begin(), Status::kOk);
  for (const Step x : {Step{0, 0}, Step{1, 0}, Step{2, 1}}) ASSERT_EQ(set.Append(x), Status::kOk);
  EXPECT_EQ(ValidateTrajectories(mdp, set), Status::kOk);
  ASSERT_EQ(set.Begin(), Status::kOk);
  for (const Step x : {Step{1, 0}, Step{2, 0}, Step{kHidden, kHidden}}) ASSERT_EQ(set.Append(x), Status::kOk);
  std::int32_t trajectory = -1, step = -1;
  EXPECT_EQ(ValidateTrajectories(mdp, set, &trajectory, &step), Status::kAfterTerminal);
  EXPECT_EQ(trajectory, 1);
  EXPECT_EQ(step, 1);
}

}  // namespace
}  // namespace irl
