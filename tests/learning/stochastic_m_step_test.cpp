#include "irl/learning/stochastic_m_step.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "irl/learning/e_step.hpp"
#include "learning_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::MakeRandomProblem;
using testing::SampleExpert;

/// An M-step configuration: the variant, the policy, and kSgd's visitation.
struct Config {
  StochasticMStep variant;
  SgdPolicy policy;
  SgdVisitation visitation;
};

class StochasticMSteps : public ::testing::TestWithParam<Config> {};

/// The E-step's step marginals of `count` expert trajectories of length 10 on the seed's
/// problem, as an E-step over complete data gives them.
struct CompleteData {
  testing::RandomProblem problem;
  std::vector<std::int32_t> expert;
  std::vector<double> marginals;
  std::vector<double> entry;  ///< DemonstrationStatistics::entry of the same E-step
};
CompleteData MakeCompleteData(std::uint64_t seed, int count) {
  CompleteData d;
  d.problem = MakeRandomProblem(seed);
  const MdpView mdp = d.problem.mdp();
  auto demos = SampleExpert(d.problem, count, 10, seed + 1000, &d.expert);
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 10) + DemonstrationStatistics::Bytes(mdp.sizes, 10));
  EStepWorkspace ew;
  DemonstrationStatistics stats;
  if (ew.Create(buffer.arena, mdp.sizes, 10) != Status::kOk || stats.Create(buffer.arena, mdp.sizes, 10) != Status::kOk) {
    return d;
  }
  std::vector<double> uniform(mdp.sizes.rows(), 0.25);
  d.marginals.assign(10 * mdp.sizes.rows(), 0.0);
  EStepModel model;
  model.policy = uniform;
  EStepOutput out;
  out.stats = &stats;
  out.step_marginals = d.marginals;
  if (ExpectationByForwardBackward(mdp, *demos, model, ew, out) != Status::kOk) d.marginals.clear();
  d.entry.assign(stats.entries().begin(), stats.entries().end());
  return d;
}

/// Runs the M-step from zero weights on `data` and returns the weights.
std::vector<double> RunMStep(const CompleteData& data, const StochasticMStepOptions& options, OptimizerSummary* summary) {
  const MdpView mdp = data.problem.mdp();
  ArenaBuffer buffer(MaxEntWorkspace::Bytes(mdp.sizes, 10) + StochasticMStepWorkspace::Bytes(mdp.sizes));
  MaxEntWorkspace mw;
  StochasticMStepWorkspace sw;
  std::vector<double> theta(4, 0.0);
  if (mw.Create(buffer.arena, mdp.sizes, 10) != Status::kOk || sw.Create(buffer.arena, mdp.sizes) != Status::kOk ||
      SolveStochasticMStep(mdp, data.marginals, data.entry, 10, options, mw, sw, theta, summary) != Status::kOk) {
    return {};
  }
  return theta;
}

// With no policy refresh during the solve, carrying mu_{t-1} forward and recomputing mu_t from
// mu_0 are the same computation up to rounding; so they are when the refreshes fall at t = 0
// (a refresh interval that divides the horizon). Refreshes every 3 updates of a horizon of 10
// change the policy in the middle of a pass, and the two differ.
TEST(StochasticMStep, RecursiveAndCarriedVisitationAgreeUntilThePolicyChanges) {
  const CompleteData data = MakeCompleteData(3, 50);
  ASSERT_FALSE(data.marginals.empty());
  StochasticMStepOptions options;
  options.variant = StochasticMStep::kSgd;
  options.iterations = 500;
  options.policy_refresh = 1000;  // never within the 500 updates
  options.visitation = SgdVisitation::kCarried;
  const std::vector<double> carried = RunMStep(data, options, nullptr);
  options.visitation = SgdVisitation::kRecursive;
  const std::vector<double> recursive = RunMStep(data, options, nullptr);
  ASSERT_EQ(carried.size(), 4u);
  ASSERT_EQ(recursive.size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) EXPECT_NEAR(carried[f], recursive[f], 1e-9) << f;
  options.policy_refresh = 10;
  options.visitation = SgdVisitation::kCarried;
  const std::vector<double> carried_at_zero = RunMStep(data, options, nullptr);
  options.visitation = SgdVisitation::kRecursive;
  const std::vector<double> recursive_at_zero = RunMStep(data, options, nullptr);
  for (std::size_t f = 0; f < 4; ++f) EXPECT_NEAR(carried_at_zero[f], recursive_at_zero[f], 1e-9) << f;
  options.policy_refresh = 3;
  options.visitation = SgdVisitation::kCarried;
  const std::vector<double> carried_refreshed = RunMStep(data, options, nullptr);
  options.visitation = SgdVisitation::kRecursive;
  const std::vector<double> recursive_refreshed = RunMStep(data, options, nullptr);
  double largest = 0.0;
  for (std::size_t f = 0; f < 4; ++f) largest = std::max(largest, std::abs(carried_refreshed[f] - recursive_refreshed[f]));
  EXPECT_GT(largest, 1e-6);
}

TEST(StochasticMStep, StationaryPolicyNeedsADiscountBelowOne) {
  CompleteData data = MakeCompleteData(4, 20);
  ASSERT_FALSE(data.marginals.empty());
  ASSERT_EQ(data.problem.storage->SetDiscount(1.0), Status::kOk);
  StochasticMStepOptions options;
  options.policy = SgdPolicy::kStationary;
  options.iterations = 10;
  const MdpView mdp = data.problem.mdp();
  ArenaBuffer buffer(MaxEntWorkspace::Bytes(mdp.sizes, 10) + StochasticMStepWorkspace::Bytes(mdp.sizes));
  MaxEntWorkspace mw;
  StochasticMStepWorkspace sw;
  ASSERT_EQ(mw.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(sw.Create(buffer.arena, mdp.sizes), Status::kOk);
  std::vector<double> theta(4, 0.0);
  EXPECT_EQ(SolveStochasticMStep(mdp, data.marginals, data.entry, 10, options, mw, sw, theta, nullptr), Status::kInvalidArgument);
}

TEST_P(StochasticMSteps, RecoverTheExpertsBehaviourFromCompleteData) {
  int good = 0;
  const int trials = 10;
  for (std::uint64_t seed = 1; seed <= trials; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto p = MakeRandomProblem(seed);
    const MdpView mdp = p.mdp();
    std::vector<std::int32_t> expert;
    auto demos = SampleExpert(p, 50, 10, seed + 1000, &expert);
    ArenaBuffer buffer(MaxEntWorkspace::Bytes(mdp.sizes, 10) + StochasticMStepWorkspace::Bytes(mdp.sizes) +
                       EStepWorkspace::Bytes(mdp.sizes, 10) + DemonstrationStatistics::Bytes(mdp.sizes, 10));
    MaxEntWorkspace mw;
    StochasticMStepWorkspace sw;
    EStepWorkspace ew;
    DemonstrationStatistics stats;
    ASSERT_EQ(mw.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
    ASSERT_EQ(sw.Create(buffer.arena, mdp.sizes), Status::kOk);
    ASSERT_EQ(ew.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
    ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
    // The empirical step distribution, as an E-step over complete data gives it.
    std::vector<double> uniform(24, 0.25), marginals(10 * 24);
    EStepModel model;
    model.policy = uniform;
    EStepOutput out;
    out.stats = &stats;
    out.step_marginals = marginals;
    ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, ew, out), Status::kOk);
    StochasticMStepOptions options;
    options.variant = GetParam().variant;
    options.policy = GetParam().policy;
    options.visitation = GetParam().visitation;
    options.iterations = 3000;
    std::vector<double> theta(4, 0.0);
    OptimizerSummary summary;
    ASSERT_EQ(SolveStochasticMStep(mdp, marginals, stats.entries(), 10, options, mw, sw, theta, &summary), Status::kOk);
    EXPECT_EQ(summary.iterations, 3000);
    // Score: the learned reward's optimal policy agrees with the expert's.
    ArenaBuffer vb(ValueIterationWorkspace::Bytes(6));
    ValueIterationWorkspace vw;
    ASSERT_EQ(vw.Create(vb.arena, 6), Status::kOk);
    std::vector<double> reward(24), v(6);
    std::vector<std::int32_t> learned(6);
    ASSERT_EQ(ComputeReward(mdp, theta, reward), Status::kOk);
    ASSERT_EQ(SolveValueIteration(mdp, reward, {}, vw, v, learned, nullptr), Status::kOk);
    int same = 0;
    for (std::size_t s = 0; s < 6; ++s) same += learned[s] == expert[s] ? 1 : 0;
    good += same >= 5 ? 1 : 0;
  }
  EXPECT_GE(good, 7);
}

INSTANTIATE_TEST_SUITE_P(
    AllVariants, StochasticMSteps,
    ::testing::Values(Config{StochasticMStep::kSgd, SgdPolicy::kTimeIndexed, SgdVisitation::kCarried},
                      Config{StochasticMStep::kSgd, SgdPolicy::kTimeIndexed, SgdVisitation::kRecursive},
                      Config{StochasticMStep::kSgd, SgdPolicy::kStationary, SgdVisitation::kRecursive},
                      Config{StochasticMStep::kSgdApprox, SgdPolicy::kTimeIndexed, SgdVisitation::kCarried},
                      Config{StochasticMStep::kSgdApprox, SgdPolicy::kStationary, SgdVisitation::kCarried},
                      Config{StochasticMStep::kSgdEmpirical, SgdPolicy::kTimeIndexed, SgdVisitation::kCarried},
                      Config{StochasticMStep::kSgdEmpirical, SgdPolicy::kStationary, SgdVisitation::kCarried}));

}  // namespace
}  // namespace irl

namespace irl {
namespace {

// The refresh schedule, counted by the M-step's own policy sweeps: a time-indexed refresh is
// `horizon` sweeps, made before update 0, after every r-th update and once at the end, so
// 100 updates make (floor(99 / r) + 2) refreshes.
TEST(StochasticMStep, RefreshesItsPolicyOnTheScheduleItIsGiven) {
  const CompleteData data = MakeCompleteData(4, 20);
  ASSERT_FALSE(data.marginals.empty());
  const MdpView mdp = data.problem.mdp();
  ArenaBuffer buffer(MaxEntWorkspace::Bytes(mdp.sizes, 10) + StochasticMStepWorkspace::Bytes(mdp.sizes));
  MaxEntWorkspace mw;
  StochasticMStepWorkspace sw;
  ASSERT_EQ(mw.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(sw.Create(buffer.arena, mdp.sizes), Status::kOk);
  struct Case {
    int horizon;
    int refresh;  ///< the option; 0 is the default schedule
    std::int64_t sweeps;
  };
  // Default: r = max(10, horizon) = 10 at horizons 7 and 10. Explicit intervals are kept as
  // given, also when they do not divide the horizon.
  const Case cases[] = {{7, 0, 11 * 7}, {10, 0, 11 * 10}, {10, 3, 35 * 10}, {10, 7, 16 * 10}, {7, 1, 101 * 7}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "horizon " << c.horizon << ", policy_refresh " << c.refresh);
    StochasticMStepOptions options;
    options.variant = StochasticMStep::kSgdApprox;
    options.iterations = 100;
    options.policy_refresh = c.refresh;
    std::vector<double> theta(4, 0.0);
    OptimizerSummary summary;
    ASSERT_EQ(SolveStochasticMStep(mdp, data.marginals, data.entry, c.horizon, options, mw, sw, theta, &summary), Status::kOk);
    EXPECT_EQ(summary.iterations, 100);
    EXPECT_EQ(summary.policy_sweeps, c.sweeps);
  }
  StochasticMStepOptions negative;
  negative.policy_refresh = -1;
  EXPECT_EQ(negative.Validate(), Status::kInvalidOptions);
}

}  // namespace
}  // namespace irl
