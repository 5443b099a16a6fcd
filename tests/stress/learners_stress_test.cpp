// Stress tests of the learners (learning/*.hpp): weights of magnitude 1e6 (so the soft-max
// policies they induce are deterministic to double precision), discount 0.999, near-deterministic
// and near-uniform transitions, demonstrations with every state hidden, one trajectory of one
// step, and trajectories longer than a workspace. Each call returns kOk with finite outputs, or
// the documented error status.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "stress_support.hpp"

namespace irl::stress {
namespace {

constexpr int kLength = 12;    ///< steps per demonstration
constexpr int kCapacity = 16;  ///< horizon the workspaces are built for

RandomProblem SmallProblem(std::uint64_t seed, Transitions transitions) {
  StressSpec spec;
  spec.transitions = transitions;
  spec.states = 6;
  return MakeStressProblem(seed, spec);
}

/// The MDP's reward scaled to huge weights gives a soft policy that is deterministic to double
/// precision: pi(a | s) is exactly 0 for every action more than ~745 worse than the best.
std::vector<double> HugeWeightPolicy(const RandomProblem& p, int horizon) {
  return testing::SoftPolicy(p.mdp(), p.weights, horizon);
}

/// Steps t with sum over (s, a) of the marginal not within 1e-9 of 1 (all trajectories have
/// the same length, so every step's marginals are one distribution).
int StepsNotSummingToOne(std::span<const double> marginals, std::size_t rows, int horizon) {
  int bad = 0;
  for (int t = 0; t < horizon; ++t) {
    double total = 0.0;
    for (std::size_t r = 0; r < rows; ++r) total += marginals[static_cast<std::size_t>(t) * rows + r];
    bad += std::abs(total - 1.0) <= 1e-9 ? 0 : 1;
  }
  return bad;
}

TEST(StressedDemonstrations, HiddenEverythingOneStepAndOverlongTrajectoriesGiveTheirStatus) {
  const RandomProblem p = SmallProblem(1, Transitions::kRandom);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(DemonstrationStatistics::Bytes(mdp.sizes, kCapacity));
  DemonstrationStatistics stats;
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, kCapacity), Status::kOk);
  auto hidden = SampleUniform(mdp, 5, kLength, 11);
  HideEverything(*hidden);
  EXPECT_EQ(ComputeDemonstrationStatistics(mdp, *hidden, HiddenSteps::kRequireComplete, 1.0, stats),
            Status::kHiddenData);
  EXPECT_EQ(ComputeDemonstrationStatistics(mdp, *hidden, HiddenSteps::kDropHidden, 1.0, stats), Status::kHiddenData);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *hidden, HiddenSteps::kObservedOnly, kSlowDiscount, stats),
            Status::kOk);
  EXPECT_EQ(stats.horizon, kLength);
  EXPECT_EQ(stats.used_steps, 0);
  for (const double c : stats.feature_counts) EXPECT_EQ(c, 0.0);
  // Nothing observed: the start distribution is the MDP's, uniform over 6 states.
  for (const double s : stats.start) EXPECT_NEAR(s, 1.0 / 6.0, 1e-15);

  Demonstrations one;
  ASSERT_EQ(one.Begin(), Status::kOk);
  ASSERT_EQ(one.Append(Step{2, 1}), Status::kOk);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, one, HiddenSteps::kRequireComplete, 1.0, stats), Status::kOk);
  EXPECT_EQ(stats.horizon, 1);
  EXPECT_EQ(stats.start[2], 1.0);
  for (std::int32_t f = 0; f < 4; ++f) EXPECT_EQ(stats.feature_counts[static_cast<std::size_t>(f)], mdp.Feature(2, 1, f));

  auto longer = SampleUniform(mdp, 2, kCapacity + 1, 12);
  EXPECT_EQ(ComputeDemonstrationStatistics(mdp, *longer, HiddenSteps::kRequireComplete, 1.0, stats),
            Status::kCapacityExceeded);
}

class StressedEStep : public ::testing::TestWithParam<Transitions> {};

TEST_P(StressedEStep, ForwardBackwardOverFullyHiddenTrajectoriesGivesDistributions) {
  const RandomProblem p = SmallProblem(2, GetParam());
  const MdpView mdp = p.mdp();
  constexpr int kLong = 60;
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, kLong) + DemonstrationStatistics::Bytes(mdp.sizes, kLong));
  EStepWorkspace w;
  DemonstrationStatistics stats;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, kLong), Status::kOk);
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, kLong), Status::kOk);
  auto set = SampleUniform(mdp, 4, kLong, 21);
  HideEverything(*set);
  const std::vector<double> pi = HugeWeightPolicy(p, kLong);
  ASSERT_FALSE(pi.empty());
  std::vector<double> marginals(kLong * mdp.sizes.rows());
  EStepModel model;
  model.policy = pi;
  model.discount = kSlowDiscount;
  EStepOutput out;
  out.stats = &stats;
  out.step_marginals = marginals;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *set, model, w, out), Status::kOk);
  EXPECT_EQ(FirstNonFinite(marginals), -1);
  EXPECT_EQ(FirstNonFinite(stats.feature_counts), -1);
  EXPECT_EQ(StepsNotSummingToOne(marginals, mdp.sizes.rows(), kLong), 0);
  // Nothing is observed, so the observations have probability 1 (up to the action floor).
  EXPECT_NEAR(out.log_likelihood, 0.0, 1e-8);
  // Binary features, discounted step weights: each count is in [0, sum_t 0.999^t].
  double bound = 0.0;
  for (int t = 0; t < kLong; ++t) bound += std::pow(kSlowDiscount, t);
  for (const double c : stats.feature_counts) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, bound + 1e-9);
  }
}

TEST_P(StressedEStep, ObservationsTheHugeWeightPolicyRulesOutNeedTheActionFloor) {
  const RandomProblem p = SmallProblem(3, GetParam());
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, kLength) + DemonstrationStatistics::Bytes(mdp.sizes, kLength));
  EStepWorkspace w;
  DemonstrationStatistics stats;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  auto set = SampleUniform(mdp, 10, kLength, 31);
  HideEvery(*set, 3, 1);
  const std::vector<double> pi = HugeWeightPolicy(p, kLength);
  EStepModel model;
  model.policy = pi;
  EStepOutput out;
  out.stats = &stats;
  // Uniformly chosen actions are impossible under the huge-weight policy; the default floor of
  // 1e-12 keeps the observations possible, with a very small but finite likelihood.
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *set, model, w, out), Status::kOk);
  EXPECT_TRUE(std::isfinite(out.log_likelihood));
  EXPECT_LT(out.log_likelihood, -27.0);  // at least one action of probability ~1e-12
  EXPECT_EQ(FirstNonFinite(stats.feature_counts), -1);
  model.action_floor = 0.0;
  EXPECT_EQ(ExpectationByForwardBackward(mdp, *set, model, w, out), Status::kNumericalFailure);
}

TEST_P(StressedEStep, EnumerationAgreesOnOneHiddenStepAndRefusesTooManyCompletions) {
  const RandomProblem p = SmallProblem(4, GetParam());
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(2 * EStepWorkspace::Bytes(mdp.sizes, kLength) +
                     2 * DemonstrationStatistics::Bytes(mdp.sizes, kLength));
  EStepWorkspace w;
  DemonstrationStatistics by_enumeration;
  DemonstrationStatistics by_chain;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  ASSERT_EQ(by_enumeration.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  ASSERT_EQ(by_chain.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  const std::vector<double> pi = HugeWeightPolicy(p, 1);
  EStepModel model;
  model.policy = pi;
  Demonstrations one;
  ASSERT_EQ(one.Begin(), Status::kOk);
  ASSERT_EQ(one.Append(Step{}), Status::kOk);
  EStepOutput a;
  a.stats = &by_enumeration;
  EStepOutput b;
  b.stats = &by_chain;
  ASSERT_EQ(ExpectationByEnumeration(mdp, one, model, 1000, w, a), Status::kOk);
  ASSERT_EQ(ExpectationByForwardBackward(mdp, one, model, w, b), Status::kOk);
  for (std::size_t f = 0; f < 4; ++f) {
    EXPECT_NEAR(by_enumeration.feature_counts[f], by_chain.feature_counts[f], 1e-12) << f;
  }
  auto set = SampleUniform(mdp, 1, kLength, 41);
  HideEverything(*set);
  EXPECT_EQ(ExpectationByEnumeration(mdp, *set, model, 1000, w, a), Status::kCapacityExceeded);
}

TEST_P(StressedEStep, GibbsSamplersOverFullyHiddenTrajectoriesGiveDistributions) {
  const RandomProblem p = SmallProblem(5, GetParam());
  const MdpView mdp = p.mdp();
  auto set = SampleUniform(mdp, 3, kLength, 51);
  HideEverything(*set);
  const std::vector<double> pi = HugeWeightPolicy(p, kLength);
  for (const GibbsSampler sampler : {GibbsSampler::kGibbs, GibbsSampler::kBlocked, GibbsSampler::kMultiStepBlocked}) {
    SCOPED_TRACE(::testing::Message() << "sampler " << static_cast<int>(sampler));
    GibbsOptions options;
    options.sampler = sampler;
    options.max_samples = 200;
    options.max_chains = 3;
    ArenaBuffer buffer(GibbsWorkspace::Bytes(mdp.sizes, set->total_steps(), kLength, options.block_length) +
                       DemonstrationStatistics::Bytes(mdp.sizes, kLength));
    GibbsWorkspace w;
    DemonstrationStatistics stats;
    ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, set->total_steps(), kLength, options.block_length), Status::kOk);
    ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
    std::vector<double> marginals(kLength * mdp.sizes.rows());
    EStepModel model;
    model.policy = pi;
    EStepOutput out;
    out.stats = &stats;
    out.step_marginals = marginals;
    GibbsSummary summary;
    ASSERT_EQ(ExpectationByGibbs(mdp, *set, model, options, w, out, &summary), Status::kOk);
    EXPECT_GT(summary.samples, 0);
    EXPECT_EQ(FirstNonFinite(stats.feature_counts), -1);
    EXPECT_EQ(StepsNotSummingToOne(marginals, mdp.sizes.rows(), kLength), 0);
    for (const double c : stats.feature_counts) {
      EXPECT_GE(c, 0.0);
      EXPECT_LE(c, kLength + 1e-9);
    }
    // A chain workspace for fewer steps than the demonstrations is refused.
    ArenaBuffer small(GibbsWorkspace::Bytes(mdp.sizes, set->total_steps() - 1, kLength, options.block_length));
    GibbsWorkspace too_small;
    ASSERT_EQ(too_small.Create(small.arena, mdp.sizes, set->total_steps() - 1, kLength, options.block_length),
              Status::kOk);
    EXPECT_EQ(ExpectationByGibbs(mdp, *set, model, options, too_small, out, nullptr), Status::kCapacityExceeded);
  }
}

INSTANTIATE_TEST_SUITE_P(AllRowKinds, StressedEStep,
                         ::testing::Values(Transitions::kRandom, Transitions::kNearDeterministic,
                                           Transitions::kNearUniform));

TEST(StressedOptimizers, HugeScaleObjectivesStayFiniteAndNanStartsAreNumericalFailures) {
  // f(x) = sum_i (x_i - 1e6 c_i)^2 with c = (0.3, -0.7, 0.5): values up to ~1e12.
  const double c[3] = {0.3, -0.7, 0.5};
  auto quadratic = [&](std::span<const double> x, double* value, std::span<double> gradient) {
    double f = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double d = x[i] - kHugeWeight * c[i];
      f += d * d;
      if (!gradient.empty()) gradient[i] = 2.0 * d / kHugeWeight;
    }
    *value = f;
    return Status::kOk;
  };
  ArenaBuffer buffer(NelderMeadWorkspace::Bytes(3) + AegWorkspace::Bytes(3));
  NelderMeadWorkspace nw;
  AegWorkspace aw;
  ASSERT_EQ(nw.Create(buffer.arena, 3), Status::kOk);
  ASSERT_EQ(aw.Create(buffer.arena, 3), Status::kOk);
  std::vector<double> x = {0.0, 0.0, 0.0};
  NelderMeadOptions nm;
  nm.initial_step = 1e5;
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeNelderMead(quadratic, nm, nw, x, &summary), Status::kOk);
  EXPECT_EQ(FirstNonFinite(x), -1);
  EXPECT_TRUE(std::isfinite(summary.best_value));
  EXPECT_LT(summary.best_value, 3.0 * 1e10);  // started at 0.83e12
  std::vector<double> y = {kHugeWeight, -kHugeWeight, kHugeWeight};
  ASSERT_EQ(MinimizeAeg(quadratic, AegOptions{}, aw, y, &summary), Status::kOk);
  EXPECT_EQ(FirstNonFinite(y), -1);
  EXPECT_TRUE(std::isfinite(summary.best_value));
  EXPECT_LE(summary.best_value, 1.49e12 + 1.0);  // no worse than the start, f(1e6, -1e6, 1e6) = 1.49e12

  auto nan = [](std::span<const double>, double* value, std::span<double> gradient) {
    *value = std::numeric_limits<double>::quiet_NaN();
    for (double& g : gradient) g = 0.0;
    return Status::kOk;
  };
  std::vector<double> z = {1.0, 2.0, 3.0};
  EXPECT_EQ(MinimizeNelderMead(nan, nm, nw, z, nullptr), Status::kNumericalFailure);
  EXPECT_EQ(MinimizeAeg(nan, AegOptions{}, aw, z, nullptr), Status::kNumericalFailure);
}

/// A MaxEnt (and Hidden Data EM) workspace and statistics for one problem.
struct Learner {
  explicit Learner(const MdpView& mdp, int capacity = kCapacity)
      : buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, capacity, 20 * capacity, 3) +
               DemonstrationStatistics::Bytes(mdp.sizes, capacity) + IrlStarWorkspace::Bytes(mdp.sizes, capacity)) {
    ok = em.Create(buffer.arena, mdp.sizes, capacity, 20 * capacity, 3) == Status::kOk &&
         stats.Create(buffer.arena, mdp.sizes, capacity) == Status::kOk &&
         irl_star.Create(buffer.arena, mdp.sizes, capacity) == Status::kOk;
  }
  ArenaBuffer buffer;
  HiddenDataEmWorkspace em;
  DemonstrationStatistics stats;
  IrlStarWorkspace irl_star;
  bool ok = false;
};

class StressedLearners : public ::testing::TestWithParam<Transitions> {};

TEST_P(StressedLearners, MaxEntFromHugeStartingWeightsStaysFinite) {
  const RandomProblem p = SmallProblem(6, GetParam());
  const MdpView mdp = p.mdp();
  Learner l(mdp);
  ASSERT_TRUE(l.ok);
  const auto demos = testing::SampleExpert(p, 10, kLength, 61);
  ASSERT_EQ(demos->size(), 10);
  for (const double discount : {1.0, kSlowDiscount}) {
    SCOPED_TRACE(::testing::Message() << "discount " << discount);
    ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, discount, l.stats),
              Status::kOk);
    MaxEntOptions options;
    options.discount = discount;
    options.optimizer.max_iterations = 60;
    std::vector<double> theta = {kHugeWeight, -kHugeWeight, kHugeWeight, -kHugeWeight};
    OptimizerSummary summary;
    ASSERT_EQ(SolveMaxEnt(mdp, l.stats, options, l.em.maxent, theta, &summary), Status::kOk);
    EXPECT_EQ(FirstNonFinite(theta), -1);
    EXPECT_TRUE(std::isfinite(summary.best_value));
    EXPECT_EQ(FirstNonFinite(l.em.maxent.Policy(mdp, kLength)), -1);
  }
  // One trajectory of one step.
  Demonstrations one;
  ASSERT_EQ(one.Begin(), Status::kOk);
  ASSERT_EQ(one.Append(demos->Trajectory(0)[0]), Status::kOk);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, one, HiddenSteps::kRequireComplete, 1.0, l.stats), Status::kOk);
  std::vector<double> theta(4, 0.0);
  ASSERT_EQ(SolveMaxEnt(mdp, l.stats, MaxEntOptions{}, l.em.maxent, theta, nullptr), Status::kOk);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  // Statistics over a longer horizon than the MaxEnt workspace holds.
  Learner narrow(mdp, 4);
  ASSERT_TRUE(narrow.ok);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, l.stats), Status::kOk);
  EXPECT_EQ(SolveMaxEnt(mdp, l.stats, MaxEntOptions{}, narrow.em.maxent, theta, nullptr), Status::kCapacityExceeded);
}

TEST_P(StressedLearners, IrlStarWithDiscount0999HugeWeightsAndNothingObservedStaysFinite) {
  const RandomProblem p = SmallProblem(7, GetParam());
  const MdpView mdp = p.mdp();
  Learner l(mdp);
  ASSERT_TRUE(l.ok);
  auto demos = testing::SampleExpert(p, 6, kLength, 71);
  IrlStarOptions options;
  options.optimizer.max_evaluations = 20;
  options.optimizer.initial_step = 1e5;
  std::vector<double> theta = {kHugeWeight, -kHugeWeight, kHugeWeight, -kHugeWeight};
  OptimizerSummary summary;
  ASSERT_EQ(SolveIrlStar(mdp, *demos, options, l.irl_star, theta, &summary), Status::kOk);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  EXPECT_TRUE(std::isfinite(summary.best_value));
  EXPECT_GE(summary.best_value, 0.0);  // a square root
  HideEverything(*demos);
  ASSERT_EQ(SolveIrlStar(mdp, *demos, options, l.irl_star, theta, &summary), Status::kOk);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  // Nothing observed: no constraint and no Q - V term, so the objective is 0 everywhere.
  EXPECT_EQ(summary.best_value, 0.0);
  auto longer = testing::SampleExpert(p, 2, kCapacity + 1, 72);
  EXPECT_EQ(SolveIrlStar(mdp, *longer, options, l.irl_star, theta, nullptr), Status::kCapacityExceeded);
}

TEST_P(StressedLearners, HiddenDataEmOverFullyHiddenDataStaysFiniteWithEveryEAndMStep) {
  const RandomProblem p = SmallProblem(8, GetParam());
  const MdpView mdp = p.mdp();
  Learner l(mdp);
  ASSERT_TRUE(l.ok);
  auto demos = testing::SampleExpert(p, 5, kLength, 81);
  HideEverything(*demos);
  struct Variant {
    EStepMethod e;
    GibbsSampler sampler;
    MStepMethod m;
    StochasticMStep variant;
  };
  for (const Variant v :
       {Variant{EStepMethod::kForwardBackward, GibbsSampler::kGibbs, MStepMethod::kFullDual, StochasticMStep::kSgd},
        Variant{EStepMethod::kGibbs, GibbsSampler::kBlocked, MStepMethod::kFullDual, StochasticMStep::kSgd},
        Variant{EStepMethod::kForwardBackward, GibbsSampler::kGibbs, MStepMethod::kStochastic, StochasticMStep::kSgd},
        Variant{EStepMethod::kGibbs, GibbsSampler::kGibbs, MStepMethod::kStochastic, StochasticMStep::kSgdApprox},
        Variant{EStepMethod::kGibbs, GibbsSampler::kMultiStepBlocked, MStepMethod::kStochastic,
                StochasticMStep::kSgdEmpirical}}) {
    SCOPED_TRACE(::testing::Message() << "E-step " << static_cast<int>(v.e) << " sampler " << static_cast<int>(v.sampler)
                                      << " M-step " << static_cast<int>(v.m) << " variant "
                                      << static_cast<int>(v.variant));
    HiddenDataEmOptions options;
    options.e_step = v.e;
    options.gibbs.sampler = v.sampler;
    options.m_step_method = v.m;
    options.stochastic.variant = v.variant;
    options.initial_weight_range = kHugeWeight;
    options.max_iterations = 2;
    options.restarts = 2;
    options.m_step.optimizer.max_iterations = 20;
    options.stochastic.iterations = 200;
    options.gibbs.max_samples = 100;
    options.gibbs.max_chains = 2;
    std::vector<double> theta(4, 0.0);
    HiddenDataEmSummary summary;
    ASSERT_EQ(SolveHiddenDataEm(mdp, *demos, options, l.em, theta, &summary), Status::kOk);
    EXPECT_EQ(FirstNonFinite(theta), -1);
    EXPECT_TRUE(std::isfinite(summary.best_entropy));
    EXPECT_EQ(summary.restarts_run, 2);
  }
  // One trajectory of one step, and trajectories longer than the workspace.
  Demonstrations one;
  ASSERT_EQ(one.Begin(), Status::kOk);
  ASSERT_EQ(one.Append(Step{kHidden, 1}), Status::kOk);
  std::vector<double> theta(4, 0.0);
  ASSERT_EQ(SolveHiddenDataEm(mdp, one, HiddenDataEmOptions{}, l.em, theta, nullptr), Status::kOk);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  auto longer = testing::SampleExpert(p, 2, kCapacity + 1, 82);
  EXPECT_EQ(SolveHiddenDataEm(mdp, *longer, HiddenDataEmOptions{}, l.em, theta, nullptr), Status::kCapacityExceeded);
}

TEST_P(StressedLearners, StochasticMStepsClampHugeStartingWeights) {
  const RandomProblem p = SmallProblem(9, GetParam());
  const MdpView mdp = p.mdp();
  Learner l(mdp);
  ASSERT_TRUE(l.ok);
  auto demos = testing::SampleExpert(p, 5, kLength, 91);
  HideEvery(*demos, 2, 0);
  const std::vector<double> pi = HugeWeightPolicy(p, kLength);
  std::vector<double> marginals(kLength * mdp.sizes.rows());
  EStepModel model;
  model.policy = pi;
  EStepOutput out;
  out.stats = &l.stats;
  out.step_marginals = marginals;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, l.em.e_step, out), Status::kOk);
  for (const StochasticMStep variant : {StochasticMStep::kSgd, StochasticMStep::kSgdApprox, StochasticMStep::kSgdEmpirical}) {
    SCOPED_TRACE(::testing::Message() << "variant " << static_cast<int>(variant));
    StochasticMStepOptions options;
    options.variant = variant;
    options.iterations = 300;
    std::vector<double> theta = {kHugeWeight, -kHugeWeight, kHugeWeight, -kHugeWeight};
    OptimizerSummary summary;
    ASSERT_EQ(SolveStochasticMStep(mdp, marginals, l.stats.entries(), kLength, options, l.em.maxent, l.em.stochastic, theta, &summary),
              Status::kOk);
    EXPECT_EQ(FirstNonFinite(theta), -1);
    for (const double x : theta) EXPECT_LE(std::abs(x), options.max_magnitude);
    EXPECT_EQ(FirstNonFinite(l.em.maxent.Policy(mdp, kLength)), -1);
  }
}

INSTANTIATE_TEST_SUITE_P(AllRowKinds, StressedLearners,
                         ::testing::Values(Transitions::kRandom, Transitions::kNearDeterministic,
                                           Transitions::kNearUniform));

}  // namespace
}  // namespace irl::stress
