#include "irl/learning/gibbs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "learning_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::MakeRandomProblem;
using testing::SampleExpert;
using testing::SoftPolicy;

struct Problem {
  testing::RandomProblem p;
  std::unique_ptr<testing::Demonstrations> demos;
  std::vector<double> policy;
  std::vector<double> exact_counts;
  std::vector<double> exact_marginals;
};

/// How the steps of the problem's trajectories are hidden.
enum class Hiding {
  kScattered,  ///< each step: both hidden with probability 0.2, else the action with 0.13
  kLongRun,    ///< steps 1 to 4 of every trajectory hidden, both state and action
};

/// 10 trajectories of length 6 hidden as `hiding` says, and their exact expectation.
std::unique_ptr<Problem> MakeProblem(std::uint64_t seed, Hiding hiding = Hiding::kScattered) {
  auto x = std::make_unique<Problem>();
  x->p = MakeRandomProblem(seed);
  const MdpView mdp = x->p.mdp();
  x->demos = SampleExpert(x->p, 10, 6, seed + 3);
  Rng rng(seed + 5);
  for (std::int32_t i = 0; i < x->demos->size(); ++i) {
    const std::span<Step> steps = x->demos->MutableTrajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      Step& s = steps[t];
      if (hiding == Hiding::kLongRun) {
        if (t >= 1 && t <= 4) s = Step{};
        continue;
      }
      const double u = rng.NextDouble();
      if (u < 0.2) s = Step{};
      else if (u < 0.33) s.action = kHidden;
    }
  }
  x->policy = SoftPolicy(mdp, {0.4, -0.2, 0.9, -0.5}, 6);
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 6) + DemonstrationStatistics::Bytes(mdp.sizes, 6));
  EStepWorkspace w;
  DemonstrationStatistics stats;
  if (w.Create(buffer.arena, mdp.sizes, 6) != Status::kOk || stats.Create(buffer.arena, mdp.sizes, 6) != Status::kOk) {
    return nullptr;
  }
  x->exact_marginals.assign(6 * mdp.sizes.rows(), 0.0);
  EStepModel model;
  model.policy = x->policy;
  EStepOutput out;
  out.stats = &stats;
  out.step_marginals = x->exact_marginals;
  if (ExpectationByForwardBackward(mdp, *x->demos, model, w, out) != Status::kOk) return nullptr;
  x->exact_counts.assign(stats.feature_counts.begin(), stats.feature_counts.end());
  return x;
}

struct Estimate {
  std::vector<double> counts, marginals;
  GibbsSummary summary;
};

Estimate RunGibbs(const Problem& x, GibbsOptions options) {
  const MdpView mdp = x.p.mdp();
  Estimate e;
  ArenaBuffer buffer(GibbsWorkspace::Bytes(mdp.sizes, x.demos->total_steps(), 6, options.block_length) +
                     DemonstrationStatistics::Bytes(mdp.sizes, 6));
  GibbsWorkspace w;
  DemonstrationStatistics stats;
  if (w.Create(buffer.arena, mdp.sizes, x.demos->total_steps(), 6, options.block_length) != Status::kOk) return e;
  if (stats.Create(buffer.arena, mdp.sizes, 6) != Status::kOk) return e;
  e.marginals.assign(6 * mdp.sizes.rows(), 0.0);
  EStepModel model;
  model.policy = x.policy;
  EStepOutput out;
  out.stats = &stats;
  out.step_marginals = e.marginals;
  if (ExpectationByGibbs(mdp, *x.demos, model, options, w, out, &e.summary) != Status::kOk) return e;
  e.counts.assign(stats.feature_counts.begin(), stats.feature_counts.end());
  return e;
}

/// The largest distance between the estimate's feature counts and the exact ones.
double CountError(const Estimate& e, const Problem& x) {
  double worst = 0.0;
  for (std::size_t k = 0; k < x.exact_counts.size(); ++k) {
    worst = std::fmax(worst, std::fabs(e.counts[k] - x.exact_counts[k]));
  }
  return e.counts.size() == x.exact_counts.size() ? worst : 1e300;
}

/// 200 chains of 100 samples, every chain run to the end.
GibbsOptions LongRun(GibbsSampler sampler, std::uint64_t seed) {
  GibbsOptions options;
  options.sampler = sampler;
  options.seed = seed;
  options.tolerance = 0.0;
  options.max_samples = 100;
  options.max_chains = 200;
  return options;
}

class GibbsSamplers : public ::testing::TestWithParam<GibbsSampler> {};

TEST_P(GibbsSamplers, EstimateConvergesToTheExactExpectation) {
  // Seed 2 is left to SingleSiteMovesCannotLeaveSomeStartsOfASparseMdp.
  for (const std::uint64_t seed : {1, 3, 4}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto x = MakeProblem(seed);
    ASSERT_NE(x, nullptr);
    const Estimate e = RunGibbs(*x, LongRun(GetParam(), seed));
    ASSERT_EQ(e.counts.size(), 4u);
    EXPECT_EQ(e.summary.samples, 20000);
    EXPECT_EQ(e.summary.chains, 200);
    EXPECT_EQ(e.summary.exact_starts, 0);
    EXPECT_LT(CountError(e, *x), 0.03);
    double worst = 0.0;
    for (std::size_t i = 0; i < e.marginals.size(); ++i) {
      worst = std::fmax(worst, std::fabs(e.marginals[i] - x->exact_marginals[i]));
    }
    EXPECT_LT(worst, 0.03);
  }
}

// Four hidden steps in a row: the forward start looks one step ahead only, so its completions
// are off the posterior (by 0.05 to 0.24 in the feature counts here), and only the moves bring
// the estimate there. The cases are those where the sampler mixes on the seed's MDP; where one
// does not, see SingleSiteMovesCannotLeaveSomeStartsOfASparseMdp.
TEST(Gibbs, MovesCarryAForwardStartToThePosterior) {
  struct Case {
    GibbsSampler sampler;
    std::uint64_t seed;
  };
  const Case cases[] = {{GibbsSampler::kMultiStepBlocked, 1}, {GibbsSampler::kMultiStepBlocked, 4},
                        {GibbsSampler::kBlocked, 4}, {GibbsSampler::kGibbs, 3}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "sampler " << static_cast<int>(c.sampler) << ", seed " << c.seed);
    auto x = MakeProblem(c.seed, Hiding::kLongRun);
    ASSERT_NE(x, nullptr);
    GibbsOptions options = LongRun(c.sampler, c.seed);
    const Estimate moving = RunGibbs(*x, options);
    EXPECT_EQ(moving.summary.exact_starts, 0);
    const double moved = CountError(moving, *x);
    options.moves = false;
    const double still = CountError(RunGibbs(*x, options), *x);
    options.moves = true;
    options.start = GibbsStart::kExactDraw;
    const double exact_start = CountError(RunGibbs(*x, options), *x);
    EXPECT_GT(still, 0.05);  // the start alone is not the posterior
    EXPECT_LT(moved, still / 2.5);
    EXPECT_LT(exact_start, 0.03);
  }
}

INSTANTIATE_TEST_SUITE_P(AllSamplers, GibbsSamplers,
                         ::testing::Values(GibbsSampler::kGibbs, GibbsSampler::kBlocked,
                                           GibbsSampler::kMultiStepBlocked));

// On seed 2's sparse MDP, single-site and one-step-block moves cannot cross between some
// completions: the chains stay near their forward starts however long they burn in (the bias
// does not shrink from 5 to 2000 burn-in sweeps), while three-step blocks, or chains started
// from exact posterior draws, reach the expectation. A limit of the samplers, not of the code.
TEST(Gibbs, SingleSiteMovesCannotLeaveSomeStartsOfASparseMdp) {
  auto x = MakeProblem(2);
  ASSERT_NE(x, nullptr);
  for (const GibbsSampler sampler : {GibbsSampler::kGibbs, GibbsSampler::kBlocked}) {
    SCOPED_TRACE(::testing::Message() << "sampler " << static_cast<int>(sampler));
    GibbsOptions options = LongRun(sampler, 2);
    EXPECT_GT(CountError(RunGibbs(*x, options), *x), 0.08);
    options.burn_in = 2000;
    options.max_chains = 100;
    EXPECT_GT(CountError(RunGibbs(*x, options), *x), 0.08);
    options = LongRun(sampler, 2);
    options.start = GibbsStart::kExactDraw;
    EXPECT_LT(CountError(RunGibbs(*x, options), *x), 0.03);
  }
  EXPECT_LT(CountError(RunGibbs(*x, LongRun(GibbsSampler::kMultiStepBlocked, 2)), *x), 0.03);
}

TEST(Gibbs, ASeedFixesTheChainAndFloatDrawsAgreeInDistribution) {
  auto x = MakeProblem(7);
  ASSERT_NE(x, nullptr);
  GibbsOptions options;
  options.seed = 99;
  // Exact-draw starts, so that the comparison is of the draws' arithmetic and not of how far
  // one-step blocks mix on this MDP.
  options.start = GibbsStart::kExactDraw;
  const Estimate a = RunGibbs(*x, options);
  const Estimate b = RunGibbs(*x, options);
  ASSERT_EQ(a.counts.size(), 4u);
  EXPECT_EQ(a.counts, b.counts);
  EXPECT_EQ(a.summary.node_draws, b.summary.node_draws);
  options.arithmetic = DrawArithmetic::kFloat;
  options.tolerance = 0.0;
  options.max_samples = 100;
  options.max_chains = 200;
  const Estimate f = RunGibbs(*x, options);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(f.counts[k], x->exact_counts[k], 0.03);
}

TEST(Gibbs, StoppingRuleEndsChainsEarlyWhenTheMeanIsSteady) {
  auto x = MakeProblem(8);
  ASSERT_NE(x, nullptr);
  GibbsOptions options;
  options.tolerance = 5e-3;
  options.max_samples = 5000;
  options.max_chains = 10;
  const Estimate e = RunGibbs(*x, options);
  EXPECT_GE(e.summary.chains, 2);
  EXPECT_LT(e.summary.samples, 10 * 5000);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(e.counts[k], x->exact_counts[k], 0.15);
}

}  // namespace
}  // namespace irl
