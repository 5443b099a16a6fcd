// Learning from demonstrations shaped like a user's: episodes that end at a terminal goal,
// logs cut short, logs that start mid-way, all of unequal length, from a soft expert.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "irl/irl.hpp"
#include "learning_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::Demonstrations;
using testing::GoalGrid;
using testing::MakeGoalGrid;
using testing::SampleSoftExpert;

/// Soft-expert episodes of the grid, then reshaped as logs are: every third one starts two
/// steps late (the observer came in mid-way), every third one is cut after four steps.
std::unique_ptr<Demonstrations> UserShapedLogs(const GoalGrid& grid, int count, int max_length, std::uint64_t seed) {
  const auto episodes = SampleSoftExpert(grid.mdp(), grid.reward, count, max_length, seed);
  auto logs = std::make_unique<Demonstrations>();
  for (std::int32_t i = 0; i < episodes->size(); ++i) {
    const std::span<const Step> steps = episodes->Trajectory(i);
    std::size_t begin = 0, end = steps.size();
    if (i % 3 == 0 && steps.size() > 3) begin = 2;
    if (i % 3 == 1 && steps.size() > 4) end = 4;
    if (logs->Begin() != Status::kOk) return logs;
    for (std::size_t t = begin; t < end; ++t) {
      if (logs->Append(steps[t]) != Status::kOk) return logs;
    }
  }
  return logs;
}

/// What the logs hold: distinct lengths, and how many end in the terminal goal and elsewhere.
struct Shape {
  std::set<std::size_t> lengths;
  int finished = 0;
  int cut = 0;
};
Shape ShapeOf(const MdpView& mdp, const TrajectoryStorage& set) {
  Shape shape;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> steps = set.Trajectory(i);
    shape.lengths.insert(steps.size());
    const std::int32_t last = steps.back().state;
    (last != kHidden && mdp.IsTerminal(last) ? shape.finished : shape.cut) += 1;
  }
  return shape;
}

TEST(EpisodesOfTheirOwnLength, DualAndObjectiveAreTheFunctionsTheirGradientsDifferentiate) {
  const GoalGrid grid = MakeGoalGrid(4, 0.95);
  const MdpView mdp = grid.mdp();
  ASSERT_EQ(ValidateMdp(mdp), Status::kOk);
  const auto logs = UserShapedLogs(grid, 30, 9, 11);
  const Shape shape = ShapeOf(mdp, *logs);
  ASSERT_GE(shape.lengths.size(), 4u);
  ASSERT_GT(shape.finished, 3);
  ASSERT_GT(shape.cut, 3);
  ArenaBuffer buffer(DemonstrationStatistics::Bytes(mdp.sizes, 16) + MaxEntWorkspace::Bytes(mdp.sizes, 16));
  DemonstrationStatistics stats;
  MaxEntWorkspace w;
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  for (const double discount : {1.0, 0.9}) {
    SCOPED_TRACE(::testing::Message() << "discount " << discount);
    ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *logs, HiddenSteps::kRequireComplete, discount, stats),
              Status::kOk);
    double entered = 0.0;
    for (const double e : stats.entries()) entered += e;
    EXPECT_NEAR(entered, 1.0, 1e-12);
    for (const double l2 : {0.0, 0.05}) {
      SCOPED_TRACE(::testing::Message() << "l2 " << l2);
      const std::vector<double> theta = {0.5, -0.3, 0.2};
      std::vector<double> gradient(3), objective_gradient(3);
      double dual = 0.0, objective = 0.0;
      ASSERT_EQ(EvaluateMaxEntDual(mdp, stats, discount, theta, w, &dual, gradient), Status::kOk);
      ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, discount, l2, theta, w, &objective, objective_gradient),
                Status::kOk);
      for (std::size_t k = 0; k < 3; ++k) {
        const double h = 1e-5;
        std::vector<double> up(theta), down(theta);
        up[k] += h;
        down[k] -= h;
        double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
        ASSERT_EQ(EvaluateMaxEntDual(mdp, stats, discount, up, w, &a, {}), Status::kOk);
        ASSERT_EQ(EvaluateMaxEntDual(mdp, stats, discount, down, w, &b, {}), Status::kOk);
        ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, discount, l2, up, w, &c, {}), Status::kOk);
        ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, discount, l2, down, w, &d, {}), Status::kOk);
        EXPECT_NEAR(gradient[k], (a - b) / (2 * h), 1e-7) << "feature " << k;
        EXPECT_NEAR(objective_gradient[k], (c - d) / (2 * h), 1e-7) << "feature " << k;
      }
    }
  }
}

LearningMetrics Score(const GoalGrid& grid, const std::vector<double>& weights);

TEST(StationaryForm, DualAndObjectiveAreTheFunctionsTheirGradientsDifferentiate) {
  const GoalGrid grid = MakeGoalGrid(4, 0.9);
  const MdpView mdp = grid.mdp();
  const auto logs = UserShapedLogs(grid, 30, 9, 11);
  ArenaBuffer buffer(DemonstrationStatistics::Bytes(mdp.sizes, 16) + MaxEntWorkspace::Bytes(mdp.sizes, 16));
  DemonstrationStatistics stats;
  MaxEntWorkspace w;
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  MaxEntOptions options;
  options.policy = MaxEntPolicy::kStationary;
  options.stationary.tolerance = 1e-14;
  ASSERT_EQ(ModelDiscount(options, mdp), 0.9);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *logs, HiddenSteps::kRequireComplete, ModelDiscount(options, mdp),
                                           stats),
            Status::kOk);
  const std::vector<double> theta = {0.5, -0.3, 0.2};
  std::vector<double> gradient(3);
  double objective = 0.0;
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, options, theta, w, &objective, gradient), Status::kOk);
  for (std::size_t k = 0; k < 3; ++k) {
    const double h = 1e-5;
    std::vector<double> up(theta), down(theta);
    up[k] += h;
    down[k] -= h;
    double a = 0.0, b = 0.0;
    ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, options, up, w, &a, {}), Status::kOk);
    ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, options, down, w, &b, {}), Status::kOk);
    EXPECT_NEAR(gradient[k], (a - b) / (2 * h), 1e-7) << "feature " << k;
  }
  // The stationary form is not the time-indexed one: the two objectives differ here.
  MaxEntOptions indexed;
  double other = 0.0;
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *logs, HiddenSteps::kRequireComplete, 1.0, stats), Status::kOk);
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, stats, indexed, theta, w, &other, {}), Status::kOk);
  EXPECT_GT(std::abs(other - objective), 1e-3);
}

TEST(StationaryForm, NeedsNeitherEntrySlicesNorATimeIndexedPolicy) {
  const GoalGrid grid = MakeGoalGrid(4, 0.9);
  const MdpView mdp = grid.mdp();
  const auto logs = UserShapedLogs(grid, 30, 9, 11);
  constexpr auto kStartOnly = DemonstrationStatistics::Slices::kStartOnly;
  EXPECT_EQ(DemonstrationStatistics::Bytes(mdp.sizes, 16) - DemonstrationStatistics::Bytes(mdp.sizes, 16, kStartOnly),
            ArenaBytes<double>(16 * static_cast<std::size_t>(mdp.num_states())));
  ArenaBuffer buffer(DemonstrationStatistics::Bytes(mdp.sizes, 16) + MaxEntWorkspace::Bytes(mdp.sizes, 16) +
                     DemonstrationStatistics::Bytes(mdp.sizes, 16, kStartOnly) + MaxEntWorkspace::Bytes(mdp.sizes, 1));
  DemonstrationStatistics full, lean;
  MaxEntWorkspace w, one_slice;
  ASSERT_EQ(full.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 16), Status::kOk);
  ASSERT_EQ(lean.Create(buffer.arena, mdp.sizes, 16, kStartOnly), Status::kOk);
  ASSERT_EQ(one_slice.Create(buffer.arena, mdp.sizes, 1), Status::kOk);
  EXPECT_TRUE(lean.entry.empty());
  MaxEntOptions options;
  options.policy = MaxEntPolicy::kStationary;
  const double discount = ModelDiscount(options, mdp);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *logs, HiddenSteps::kRequireComplete, discount, full), Status::kOk);
  // The statistics reader fills the entry slices, so it refuses start-only statistics; a learner
  // that fills its own (the multi-agent E-step) gives the stationary program what it reads.
  EXPECT_EQ(ComputeDemonstrationStatistics(mdp, *logs, HiddenSteps::kRequireComplete, discount, lean),
            Status::kCapacityExceeded);
  std::copy(full.feature_counts.begin(), full.feature_counts.end(), lean.feature_counts.begin());
  std::copy(full.start.begin(), full.start.end(), lean.start.begin());
  std::copy(full.step_weights.begin(), full.step_weights.end(), lean.step_weights.begin());
  lean.horizon = full.horizon;
  lean.trajectories = full.trajectories;
  lean.used_steps = full.used_steps;
  const std::vector<double> theta = {0.5, -0.3, 0.2};
  std::vector<double> g_full(3), g_lean(3);
  double j_full = 0.0, j_lean = 0.0;
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, full, options, theta, w, &j_full, g_full), Status::kOk);
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, lean, options, theta, one_slice, &j_lean, g_lean), Status::kOk);
  EXPECT_EQ(j_lean, j_full);
  EXPECT_EQ(g_lean, g_full);
  // The time-indexed program needs both, and says so instead of reading past them.
  const MaxEntOptions indexed;
  EXPECT_EQ(EvaluateMaxEntObjective(mdp, lean, indexed, theta, w, &j_lean, g_lean), Status::kCapacityExceeded);
  EXPECT_EQ(EvaluateMaxEntObjective(mdp, full, indexed, theta, one_slice, &j_lean, g_lean), Status::kCapacityExceeded);
}

TEST(StationaryForm, HiddenDataEmLearnsTheGoalGridUnderOcclusionWithOnePolicy) {
  const GoalGrid grid = MakeGoalGrid(5, 0.95);
  const MdpView mdp = grid.mdp();
  auto episodes = SampleSoftExpert(mdp, grid.reward, 100, 60, 31);
  // The middle column is out of view.
  std::vector<std::uint8_t> hidden(25, 0);
  for (int r = 0; r < 5; ++r) hidden[static_cast<std::size_t>(5 * r + 2)] = 1;
  ASSERT_EQ(OccludeStates(hidden, *episodes), Status::kOk);
  ASSERT_TRUE(HasHiddenSteps(*episodes));
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, 60));
  HiddenDataEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 60), Status::kOk);
  HiddenDataEmOptions options;
  options.hidden_candidates = hidden;
  options.m_step.policy = MaxEntPolicy::kStationary;
  std::vector<double> theta(3);
  HiddenDataEmSummary summary;
  ASSERT_EQ(SolveHiddenDataEm(mdp, *episodes, options, w, theta, &summary), Status::kOk);
  EXPECT_GE(summary.iterations, 2);
  EXPECT_EQ(summary.weights_at_cap, 0);
  const LearningMetrics metrics = Score(grid, theta);
  EXPECT_GT(theta[0], theta[2]);  // reaching the goal is worth more than a step
  EXPECT_LT(theta[1], 0.0);       // hazards are avoided
  EXPECT_EQ(metrics.lba, 1.0);
}

TEST(EpisodesOfTheirOwnLength, ExactEStepsAgreeOnHiddenStepsOfEpisodesThatEnd) {
  const GoalGrid grid = MakeGoalGrid(3, 0.95);
  const MdpView mdp = grid.mdp();
  auto logs = UserShapedLogs(grid, 12, 6, 5);
  // The observer cannot see the middle column (cells 1, 4, 7).
  const std::uint8_t hidden[9] = {0, 1, 0, 0, 1, 0, 0, 1, 0};
  ASSERT_EQ(OccludeStates(hidden, *logs), Status::kOk);
  ASSERT_TRUE(HasHiddenSteps(*logs));
  const Shape shape = ShapeOf(mdp, *logs);
  ASSERT_GE(shape.lengths.size(), 3u);
  ASSERT_GT(shape.finished, 0);
  constexpr int kMax = 8;
  ArenaBuffer buffer(2 * DemonstrationStatistics::Bytes(mdp.sizes, kMax) + EStepWorkspace::Bytes(mdp.sizes, kMax) +
                     GibbsWorkspace::Bytes(mdp.sizes, logs->total_steps(), kMax, 3));
  DemonstrationStatistics exact, sampled;
  EStepWorkspace ew;
  GibbsWorkspace gw;
  ASSERT_EQ(exact.Create(buffer.arena, mdp.sizes, kMax), Status::kOk);
  ASSERT_EQ(sampled.Create(buffer.arena, mdp.sizes, kMax), Status::kOk);
  ASSERT_EQ(ew.Create(buffer.arena, mdp.sizes, kMax), Status::kOk);
  ASSERT_EQ(gw.Create(buffer.arena, mdp.sizes, logs->total_steps(), kMax, 3), Status::kOk);
  int horizon = 0;
  for (std::int32_t i = 0; i < logs->size(); ++i) {
    horizon = std::max(horizon, static_cast<int>(logs->Trajectory(i).size()));
  }
  // A policy with time to go: the learner's at some weights.
  const std::vector<double> policy = testing::SoftPolicy(mdp, {0.4, -0.6, 0.1}, horizon);
  ASSERT_FALSE(policy.empty());
  EStepModel model;
  model.policy = policy;
  std::vector<double> m_fb(mdp.sizes.rows() * static_cast<std::size_t>(horizon));
  std::vector<double> m_en(m_fb.size());
  EStepOutput fb{&exact, m_fb};
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *logs, model, ew, fb), Status::kOk);
  const std::vector<double> counts(exact.feature_counts.begin(), exact.feature_counts.end());
  const std::vector<double> entry(exact.entries().begin(), exact.entries().end());
  EStepOutput en{&exact, m_en};
  ASSERT_EQ(ExpectationByEnumeration(mdp, *logs, model, 1000000, ew, en), Status::kOk);
  EXPECT_NEAR(fb.log_likelihood, en.log_likelihood, 1e-10);
  for (std::size_t f = 0; f < 3; ++f) EXPECT_NEAR(counts[f], exact.feature_counts[f], 1e-12) << "feature " << f;
  for (std::size_t i = 0; i < entry.size(); ++i) EXPECT_NEAR(entry[i], exact.entries()[i], 1e-12) << "entry " << i;
  for (std::size_t i = 0; i < m_fb.size(); ++i) EXPECT_NEAR(m_fb[i], m_en[i], 1e-12) << "marginal " << i;
  // Finished episodes enter the policy at slice 0, the others with their own length to go.
  std::set<std::size_t> expected_slices, slices;
  for (std::int32_t i = 0; i < logs->size(); ++i) {
    const std::span<const Step> y = logs->Trajectory(i);
    expected_slices.insert(static_cast<std::size_t>(horizon) -
                           StepsToGo(mdp, y.back(), y.size(), static_cast<std::size_t>(horizon)));
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(horizon); ++k) {
    for (std::size_t s = 0; s < 9; ++s) {
      if (entry[k * 9 + s] > 0.0) slices.insert(k);
    }
  }
  EXPECT_EQ(slices, expected_slices);
  EXPECT_GE(slices.size(), 2u);
  EXPECT_EQ(*slices.begin(), 0u);
  // The sampled E-step estimates the same expectation.
  GibbsOptions gibbs;
  gibbs.max_chains = 40;
  gibbs.seed = 7;
  EStepOutput gout{&sampled, {}};
  ASSERT_EQ(ExpectationByGibbs(mdp, *logs, model, gibbs, gw, gout, nullptr), Status::kOk);
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_NEAR(sampled.feature_counts[f], counts[f], 0.03 * (1.0 + std::abs(counts[f]))) << "feature " << f;
  }
  double entered = 0.0;
  for (const double e : sampled.entries()) entered += e;
  EXPECT_NEAR(entered, 1.0, 1e-12);
}

/// LBA and ILE of the optimal policy of `weights` against the grid's true reward.
LearningMetrics Score(const GoalGrid& grid, const std::vector<double>& weights) {
  const MdpView mdp = grid.mdp();
  ArenaBuffer buffer(MetricsWorkspace::Bytes(mdp.num_states(), 4) + ValueIterationWorkspace::Bytes(mdp.num_states()));
  MetricsWorkspace mw;
  ValueIterationWorkspace vw;
  LearningMetrics metrics;
  std::vector<double> reward(mdp.sizes.rows()), v(static_cast<std::size_t>(mdp.num_states()));
  std::vector<std::int32_t> pi(static_cast<std::size_t>(mdp.num_states()));
  if (mw.Create(buffer.arena, mdp.num_states(), 4) != Status::kOk || vw.Create(buffer.arena, mdp.num_states()) != Status::kOk ||
      ComputeReward(mdp, weights, reward) != Status::kOk ||
      SolveValueIteration(mdp, reward, {}, vw, v, pi, nullptr) != Status::kOk ||
      EvaluateLearnedPolicy(mdp, grid.reward, pi, mw, &metrics) != Status::kOk) {
    return LearningMetrics{1e300, 0.0};
  }
  return metrics;
}

/// MaxEnt on 200 soft-expert episodes of the 5 x 5 goal grid, all but a few ending at the goal
/// after 5 to 60 steps.
struct GoalGridLearning {
  GoalGrid grid = MakeGoalGrid(5, 0.95);
  std::unique_ptr<Demonstrations> episodes = SampleSoftExpert(grid.mdp(), grid.reward, 200, 60, 21);
  ArenaBuffer buffer{DemonstrationStatistics::Bytes(grid.mdp().sizes, 60) + MaxEntWorkspace::Bytes(grid.mdp().sizes, 60)};
  DemonstrationStatistics stats;
  MaxEntWorkspace w;

  std::vector<double> Learn(MaxEntOptimizer method, double l2) {
    const MdpView mdp = grid.mdp();
    std::vector<double> weights(3, 0.0);
    if (stats.Create(buffer.arena, mdp.sizes, 60) != Status::kOk || w.Create(buffer.arena, mdp.sizes, 60) != Status::kOk ||
        ComputeDemonstrationStatistics(mdp, *episodes, HiddenSteps::kRequireComplete, 1.0, stats) != Status::kOk) {
      return {};
    }
    MaxEntOptions options;
    options.method = method;
    options.l2 = l2;
    options.optimizer.max_iterations = 2000;
    OptimizerSummary summary;
    if (SolveMaxEnt(mdp, stats, options, w, weights, &summary) != Status::kOk) return {};
    return weights;
  }
};

TEST(EpisodesOfTheirOwnLength, MaxEntWithTheL2TermLearnsAGoalThatEndsEpisodes) {
  GoalGridLearning learning;
  const Shape shape = ShapeOf(learning.grid.mdp(), *learning.episodes);
  ASSERT_GE(shape.lengths.size(), 10u);
  ASSERT_GT(shape.finished, 190);
  // The default prior precision and a stronger one: over these 200 episodes of about 12 steps
  // they weigh |theta|^2 / 2 by about 1e-3 and 4e-3 per demonstrated step.
  for (const double l2 : {MaxEntOptions{}.l2, 10.0}) {
    for (const MaxEntOptimizer method : {MaxEntOptimizer::kLbfgs, MaxEntOptimizer::kAdaptiveExponentiatedGradient}) {
      SCOPED_TRACE(::testing::Message() << (method == MaxEntOptimizer::kLbfgs ? "L-BFGS" : "AEG") << ", l2 " << l2);
      GoalGridLearning run;
      const std::vector<double> weights = run.Learn(method, l2);
      ASSERT_EQ(weights.size(), 3u);
      const LearningMetrics metrics = Score(run.grid, weights);
      EXPECT_GT(weights[0], 0.0);  // the goal is wanted
      EXPECT_LT(weights[1], 0.0);  // the hazards are not
      EXPECT_LT(weights[2], 0.0);  // nor are steps
      EXPECT_EQ(metrics.lba, 1.0);
      EXPECT_LT(metrics.ile, 1e-9);
    }
  }
}

// The finite-horizon model cannot reach the goal within the horizon as surely as the data did,
// so without the L2 term the dual has no minimum and L-BFGS follows the goal weight away.
TEST(EpisodesOfTheirOwnLength, WithoutTheL2TermTheGoalWeightRunsAway) {
  GoalGridLearning run;
  const std::vector<double> weights = run.Learn(MaxEntOptimizer::kLbfgs, 0.0);
  ASSERT_EQ(weights.size(), 3u);
  EXPECT_GT(weights[0], 1000.0);
  EXPECT_LT(Score(run.grid, weights).lba, 0.9);
}

// Demonstrations of a deterministic (optimal) expert with two of six states hidden: the counts
// to match lie where no soft-max policy reaches them. EM reports it (weights at the cap), the
// L2 term keeps the weights finite, and the kept restart's log-likelihood and entropy are those
// of an E-step at its own final weights.
TEST(HiddenDataEmOnDeterministicExperts, ReportsTheCapAndTheL2TermKeepsTheWeightsFinite) {
  auto p = testing::MakeRandomProblem(44);
  const MdpView mdp = p.mdp();
  auto demos = testing::SampleExpert(p, 10, 10, 64);
  std::vector<std::uint8_t> hidden(6, 0);
  hidden[1] = hidden[4] = 1;
  ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, 10) + EStepWorkspace::Bytes(mdp.sizes, 10) +
                     DemonstrationStatistics::Bytes(mdp.sizes, 10));
  HiddenDataEmWorkspace w;
  EStepWorkspace ew;
  DemonstrationStatistics stats;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(ew.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  for (const double l2 : {0.0, MaxEntOptions{}.l2}) {
    SCOPED_TRACE(::testing::Message() << "l2 " << l2);
    HiddenDataEmOptions options;
    options.hidden_candidates = hidden;
    options.restarts = 3;
    options.m_step.l2 = l2;
    std::vector<double> theta(4);
    HiddenDataEmSummary summary;
    ASSERT_EQ(SolveHiddenDataEm(mdp, *demos, options, w, theta, &summary), Status::kOk);
    double largest = 0.0;
    for (const double x : theta) largest = std::fmax(largest, std::abs(x));
    if (l2 == 0.0) {
      EXPECT_GT(summary.weights_at_cap, 0);
      EXPECT_GT(largest, 9000.0);
    } else {
      EXPECT_EQ(summary.weights_at_cap, 0);
      EXPECT_LT(largest, 50.0);
    }
    // An E-step under the kept weights' policy (left in the workspace) gives the summary's
    // log-likelihood and, with the dual, its entropy.
    EStepModel model;
    model.policy = w.maxent.Policy(mdp, 10);
    model.hidden_candidates = hidden;
    EStepOutput out{&stats, {}};
    ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, ew, out), Status::kOk);
    EXPECT_EQ(out.log_likelihood, summary.log_likelihood);
    double entropy = 0.0;
    ASSERT_EQ(EvaluateMaxEntDual(mdp, stats, 1.0, theta, w.maxent, &entropy, {}), Status::kOk);
    EXPECT_EQ(entropy, summary.best_entropy);
  }
}

}  // namespace
}  // namespace irl
