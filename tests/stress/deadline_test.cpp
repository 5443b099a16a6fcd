// Deadlines of every solver and learner that takes one, on a fake clock (TickClock) whose
// readings are counted, so each test knows exactly at which check the deadline passes. For each
// solver: the termination is kDeadline, the solve took no more clock readings than its checks up
// to the first one that found the deadline passed (so it stopped within one iteration of it), the
// outputs are finite, and they are the solver's answer of the last complete iterate: equal, bit
// for bit, to a rerun with the iteration count that was reached and no deadline (or, for the
// optimizers, the best point evaluated so far).
//
// Clock readings per iteration, from the code: value iteration, soft value iteration,
// discounted visitation, AEG, DBN_EM and the stochastic M-steps read the clock once at the top of
// each iteration; Nelder-Mead once per simplex iteration (after the n + 1 starting evaluations);
// the Gibbs E-step once per kept sample; the exact and Bernstein feature solvers once per pass of
// their inner Newton/BFGS loops; Hidden Data EM once per EM iteration plus what its E- and M-step
// read. The existing tests (tests/core/value_iteration_test.cpp, tests/dynamics/*,
// tests/host/lbfgs_m_step_test.cpp for the host's L-BFGS M-step) cover deadlines that have passed
// before the solve starts, and the feature solvers and L-BFGS stopping part-way; these stop every
// solver part-way at a known reading and compare with the rerun. Finite-horizon value iteration
// has no deadline (it runs exactly `horizon` sweeps).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "dynamics_test_support.hpp"
#include "irl/dynamics/dynamics.hpp"
#include "stress_support.hpp"

namespace irl::stress {
namespace {

template <class T>
void ExpectIdentical(std::span<const T> a, std::span<const T> b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "entry " << i;
}
void ExpectIdentical(const std::vector<double>& a, const std::vector<double>& b) {
  ExpectIdentical<double>(a, b);
}

RandomProblem SlowProblem(std::uint64_t seed) {
  StressSpec spec;
  spec.weight_scale = 1.0;
  return MakeStressProblem(seed, spec);  // discount 0.999: thousands of sweeps to converge
}

// ---- Planning solvers ---------------------------------------------------------------------------

TEST(Deadline, ValueIterationKeepsTheLastCompleteSweep) {
  const RandomProblem p = SlowProblem(1);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(mdp.num_states()));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const auto states = static_cast<std::size_t>(mdp.num_states());
  std::vector<double> v(states), rerun(states);
  std::vector<std::int32_t> pi(states), rerun_pi(states);
  TickClock clock;
  ValueIterationOptions options;
  options.deadline = clock.After(40);
  ValueIterationSummary summary;
  ASSERT_EQ(SolveValueIteration(mdp, p.reward, options, w, v, pi, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  // One reading before each sweep: readings 1..39 let sweeps 1..39 run, reading 40 stops it.
  EXPECT_EQ(summary.iterations, 39);
  EXPECT_EQ(clock.reads, 40);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(v), -1);
  ValueIterationOptions fixed;
  fixed.max_iterations = summary.iterations;
  ValueIterationSummary rerun_summary;
  ASSERT_EQ(SolveValueIteration(mdp, p.reward, fixed, w, rerun, rerun_pi, &rerun_summary), Status::kOk);
  EXPECT_EQ(rerun_summary.termination, Termination::kIterationLimit);
  ExpectIdentical(v, rerun);
  ExpectIdentical<std::int32_t>(pi, rerun_pi);
  EXPECT_EQ(summary.final_change, rerun_summary.final_change);
}

TEST(Deadline, SoftValueIterationKeepsTheLastCompleteSweepAndItsPolicy) {
  const RandomProblem p = SlowProblem(2);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
  SoftValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states(), mdp.num_actions()), Status::kOk);
  const auto states = static_cast<std::size_t>(mdp.num_states());
  std::vector<double> v(states), rerun(states), pi(mdp.sizes.rows()), rerun_pi(mdp.sizes.rows());
  TickClock clock;
  SoftValueIterationOptions options;
  options.deadline = clock.After(25);
  SoftValueIterationSummary summary;
  ASSERT_EQ(SolveSoftValueIteration(mdp, p.reward, options, w, v, pi, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 24);  // one reading per sweep
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(v), -1);
  EXPECT_EQ(FirstNonFinite(pi), -1);
  SoftValueIterationOptions fixed;
  fixed.max_iterations = summary.iterations;
  ASSERT_EQ(SolveSoftValueIteration(mdp, p.reward, fixed, w, rerun, rerun_pi, nullptr), Status::kOk);
  ExpectIdentical(v, rerun);
  ExpectIdentical(pi, rerun_pi);
}

TEST(Deadline, DiscountedVisitationKeepsTheLastCompleteIterate) {
  const RandomProblem p = SlowProblem(3);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(VisitationWorkspace::Bytes(mdp.num_states()));
  VisitationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const std::vector<double> pi = UniformPolicy(mdp);
  const auto states = static_cast<std::size_t>(mdp.num_states());
  std::vector<double> mu(states), rerun(states);
  TickClock clock;
  VisitationOptions options;
  options.deadline = clock.After(30);
  VisitationSummary summary;
  ASSERT_EQ(ComputeDiscountedVisitation(mdp, pi, options, w, mu, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 29);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(mu), -1);
  // After k iterations mu sums to 1 + 0.999 + ... + 0.999^k.
  double total = 0.0;
  for (const double m : mu) total += m;
  EXPECT_NEAR(total, (1.0 - std::pow(kSlowDiscount, 30)) / (1.0 - kSlowDiscount), 1e-9);
  VisitationOptions fixed;
  fixed.max_iterations = summary.iterations;
  ASSERT_EQ(ComputeDiscountedVisitation(mdp, pi, fixed, w, rerun, nullptr), Status::kOk);
  ExpectIdentical(mu, rerun);
}

// ---- Optimizers ---------------------------------------------------------------------------------

/// A smooth convex test function in 3 dimensions that records every point it is evaluated at.
struct RecordedQuadratic {
  std::vector<std::vector<double>> points;
  std::vector<double> values;
  Status operator()(std::span<const double> x, double* value, std::span<double> gradient) {
    const double target[3] = {0.8, -1.3, 2.1};
    double f = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const double d = x[i] - target[i];
      f += (1.0 + static_cast<double>(i)) * d * d;
      if (!gradient.empty()) gradient[i] = 2.0 * (1.0 + static_cast<double>(i)) * d;
    }
    *value = f;
    points.emplace_back(x.begin(), x.end());
    values.push_back(f);
    return Status::kOk;
  }
  /// The evaluated point of lowest value (the first of equals).
  [[nodiscard]] std::size_t Best() const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < values.size(); ++i) best = values[i] < values[best] ? i : best;
    return best;
  }
};

TEST(Deadline, AegReturnsTheBestPointEvaluatedBeforeTheDeadline) {
  ArenaBuffer buffer(AegWorkspace::Bytes(3));
  AegWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  RecordedQuadratic f;
  TickClock clock;
  AegOptions options;
  options.learning_rate = 0.3;
  options.deadline = clock.After(12);
  std::vector<double> x = {0.0, 0.0, 0.0};
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeAeg(f, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  // One reading and one evaluation per iteration.
  EXPECT_EQ(summary.iterations, 11);
  EXPECT_EQ(summary.evaluations, 11);
  EXPECT_EQ(f.values.size(), 11u);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(x), -1);
  const std::size_t best = f.Best();
  ExpectIdentical(x, f.points[best]);
  EXPECT_EQ(summary.best_value, f.values[best]);
  EXPECT_LT(summary.best_value, f.values[0]);
  RecordedQuadratic g;
  AegOptions fixed = options;
  fixed.deadline = Deadline{};
  fixed.max_iterations = summary.iterations;
  std::vector<double> y = {0.0, 0.0, 0.0};
  ASSERT_EQ(MinimizeAeg(g, fixed, w, y, nullptr), Status::kOk);
  ExpectIdentical(x, y);
}

TEST(Deadline, AegGivenAPassedDeadlineEvaluatesNothingAndSaysSo) {
  ArenaBuffer buffer(AegWorkspace::Bytes(3));
  AegWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  RecordedQuadratic f;
  TickClock clock;
  AegOptions options;
  options.deadline = clock.After(1);  // the first reading is already past the limit
  std::vector<double> x = {0.5, -0.25, 2.0};
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeAeg(f, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.evaluations, 0);
  EXPECT_TRUE(f.values.empty());
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(x, (std::vector<double>{0.5, -0.25, 2.0}));  // the start, unchanged
  EXPECT_TRUE(std::isnan(summary.best_value));             // not evaluated, so not 0
  EXPECT_TRUE(std::isnan(summary.gradient_norm));
}

TEST(Deadline, NelderMeadReturnsTheBestVertexBeforeTheDeadline) {
  ArenaBuffer buffer(NelderMeadWorkspace::Bytes(3));
  NelderMeadWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, 3), Status::kOk);
  RecordedQuadratic f;
  TickClock clock;
  NelderMeadOptions options;
  options.deadline = clock.After(9);
  std::vector<double> x = {0.0, 0.0, 0.0};
  OptimizerSummary summary;
  ASSERT_EQ(MinimizeNelderMead(f, options, w, x, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  // The 4 starting vertices are evaluated before the first reading; then one reading per
  // simplex iteration, each of 1 to n + 2 = 5 evaluations.
  EXPECT_EQ(summary.iterations, 8);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(static_cast<std::size_t>(summary.evaluations), f.values.size());
  EXPECT_GE(summary.evaluations, 4 + 8);
  EXPECT_LE(summary.evaluations, 4 + 8 * 5);
  const std::size_t best = f.Best();
  ExpectIdentical(x, f.points[best]);
  EXPECT_EQ(summary.best_value, f.values[best]);
  // The same run with its evaluation budget set to what the deadline left.
  RecordedQuadratic g;
  NelderMeadOptions fixed;
  fixed.max_evaluations = summary.evaluations;
  std::vector<double> y = {0.0, 0.0, 0.0};
  OptimizerSummary rerun;
  ASSERT_EQ(MinimizeNelderMead(g, fixed, w, y, &rerun), Status::kOk);
  EXPECT_EQ(rerun.iterations, summary.iterations);
  ExpectIdentical(x, y);
}

// ---- Learners -----------------------------------------------------------------------------------

constexpr int kLength = 8;

struct LearningSetup {
  explicit LearningSetup(std::uint64_t seed) : p(testing::MakeRandomProblem(seed)) {
    const MdpView mdp = p.mdp();
    demos = testing::SampleExpert(p, 20, kLength, seed + 100);
    buffer = std::make_unique<ArenaBuffer>(HiddenDataEmWorkspace::Bytes(mdp.sizes, kLength, 40 * kLength, 3) +
                                           IrlStarWorkspace::Bytes(mdp.sizes, kLength) +
                                           DemonstrationStatistics::Bytes(mdp.sizes, kLength));
    ok = demos->size() == 20 && em.Create(buffer->arena, mdp.sizes, kLength, 40 * kLength, 3) == Status::kOk &&
         irl_star.Create(buffer->arena, mdp.sizes, kLength) == Status::kOk &&
         stats.Create(buffer->arena, mdp.sizes, kLength) == Status::kOk;
  }
  RandomProblem p;
  std::unique_ptr<Demonstrations> demos;
  std::unique_ptr<ArenaBuffer> buffer;
  HiddenDataEmWorkspace em;
  IrlStarWorkspace irl_star;
  DemonstrationStatistics stats;
  bool ok = false;
};

TEST(Deadline, MaxEntKeepsTheBestWeightsOfTheCompleteAegIterations) {
  LearningSetup s(11);
  ASSERT_TRUE(s.ok);
  const MdpView mdp = s.p.mdp();
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *s.demos, HiddenSteps::kRequireComplete, 1.0, s.stats), Status::kOk);
  TickClock clock;
  MaxEntOptions options;
  options.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  options.optimizer.deadline = clock.After(7);
  std::vector<double> theta(4, 0.0);
  OptimizerSummary summary;
  ASSERT_EQ(SolveMaxEnt(mdp, s.stats, options, s.em.maxent, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 6);  // one reading per AEG iteration
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  const std::vector<double> policy(s.em.maxent.Policy(mdp, kLength).begin(), s.em.maxent.Policy(mdp, kLength).end());
  EXPECT_EQ(FirstNonFinite(policy), -1);
  // The objective at the returned weights is the best value the summary reports.
  double objective = 0.0;
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, s.stats, 1.0, options.l2, theta, s.em.maxent, &objective, {}), Status::kOk);
  EXPECT_NEAR(objective, summary.best_value, 1e-12 * (1.0 + std::abs(objective)));
  MaxEntOptions fixed;
  fixed.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  fixed.optimizer.max_iterations = summary.iterations;
  std::vector<double> rerun(4, 0.0);
  ASSERT_EQ(SolveMaxEnt(mdp, s.stats, fixed, s.em.maxent, rerun, nullptr), Status::kOk);
  ExpectIdentical(theta, rerun);
  ExpectIdentical<double>(policy, s.em.maxent.Policy(mdp, kLength));
}

TEST(Deadline, MaxEntKeepsTheLastAcceptedLbfgsStep) {
  LearningSetup s(11);
  ASSERT_TRUE(s.ok);
  const MdpView mdp = s.p.mdp();
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *s.demos, HiddenSteps::kRequireComplete, 1.0, s.stats), Status::kOk);
  TickClock clock;
  MaxEntOptions options;
  options.method = MaxEntOptimizer::kLbfgs;
  options.lbfgs.deadline = clock.After(5);
  std::vector<double> theta(4, 0.0);
  OptimizerSummary summary;
  ASSERT_EQ(SolveMaxEnt(mdp, s.stats, options, s.em.maxent, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 4);  // one reading per L-BFGS iteration, before its direction
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  double objective = 0.0;
  ASSERT_EQ(EvaluateMaxEntObjective(mdp, s.stats, 1.0, options.l2, theta, s.em.maxent, &objective, {}), Status::kOk);
  EXPECT_NEAR(objective, summary.best_value, 1e-12 * (1.0 + std::abs(objective)));
  MaxEntOptions fixed;
  fixed.method = MaxEntOptimizer::kLbfgs;
  fixed.lbfgs.max_iterations = summary.iterations;
  std::vector<double> rerun(4, 0.0);
  OptimizerSummary rerun_summary;
  ASSERT_EQ(SolveMaxEnt(mdp, s.stats, fixed, s.em.maxent, rerun, &rerun_summary), Status::kOk);
  EXPECT_EQ(rerun_summary.termination, Termination::kIterationLimit);
  ExpectIdentical(theta, rerun);
}

TEST(Deadline, IrlStarKeepsTheBestVertexOfTheCompleteSimplexIterations) {
  LearningSetup s(12);
  ASSERT_TRUE(s.ok);
  const MdpView mdp = s.p.mdp();
  TickClock clock;
  IrlStarOptions options;
  options.optimizer.deadline = clock.After(6);
  std::vector<double> theta(4, 0.0);
  OptimizerSummary summary;
  ASSERT_EQ(SolveIrlStar(mdp, *s.demos, options, s.irl_star, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 5);  // one reading per simplex iteration
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  const std::vector<std::int32_t> policy(s.irl_star.policy.begin(), s.irl_star.policy.end());
  double objective = 0.0;
  ASSERT_EQ(EvaluateIrlStarObjective(mdp, *s.demos, options, theta, s.irl_star, &objective), Status::kOk);
  EXPECT_EQ(objective, summary.best_value);
  IrlStarOptions fixed;
  fixed.optimizer.max_evaluations = summary.evaluations;
  std::vector<double> rerun(4, 0.0);
  ASSERT_EQ(SolveIrlStar(mdp, *s.demos, fixed, s.irl_star, rerun, nullptr), Status::kOk);
  ExpectIdentical(theta, rerun);
  ExpectIdentical<std::int32_t>(policy, s.irl_star.policy);
}

/// Hidden Data EM with the AEG M-step fixed at exactly 4 AEG iterations (no tolerance can end it
/// early), so that every EM iteration takes 1 + 4 = 5 clock readings.
HiddenDataEmOptions FixedWorkEm() {
  HiddenDataEmOptions options;
  options.m_step.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  options.max_iterations = 30;
  options.weight_tolerance = 0.0;
  options.m_step.optimizer.max_iterations = 4;
  options.m_step.optimizer.gradient_tolerance = 0.0;
  options.m_step.optimizer.stall_iterations = 0;
  return options;
}

class DeadlineHiddenDataEm : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(s.ok);
    std::vector<std::uint8_t> hidden(6, 0);
    hidden[2] = hidden[5] = 1;
    ASSERT_EQ(OccludeStates(hidden, *s.demos), Status::kOk);
  }
  Status Run(const HiddenDataEmOptions& options, std::vector<double>& theta, HiddenDataEmSummary* summary) {
    theta.assign(4, 0.0);
    return SolveHiddenDataEm(s.p.mdp(), *s.demos, options, s.em, theta, summary);
  }
  LearningSetup s{13};
};

TEST_F(DeadlineHiddenDataEm, StopsBetweenEmIterationsWithTheLastCompleteIterate) {
  TickClock clock;
  HiddenDataEmOptions options = FixedWorkEm();
  // Readings 1, 6 and 11 open EM iterations 1, 2 and 3; 2-5 and 7-10 are their AEG iterations.
  options.deadline = clock.After(11);
  std::vector<double> theta;
  HiddenDataEmSummary summary;
  ASSERT_EQ(Run(options, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_EQ(clock.reads, 11);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  HiddenDataEmOptions fixed = FixedWorkEm();
  fixed.max_iterations = summary.iterations;
  std::vector<double> rerun;
  HiddenDataEmSummary rerun_summary;
  ASSERT_EQ(Run(fixed, rerun, &rerun_summary), Status::kOk);
  ExpectIdentical(theta, rerun);
  // The rerun, which ended on its own, judges its weights with one more E-step at them; the cut
  // run had no time for it, so its entropy is against the E-step before its last M-step.
  EXPECT_NE(summary.best_entropy, rerun_summary.best_entropy);
}

TEST_F(DeadlineHiddenDataEm, ADeadlineAtTheStartOfAnMStepIsNotMistakenForConvergence) {
  TickClock clock;
  HiddenDataEmOptions options = FixedWorkEm();
  // Reading 11 opens EM iteration 3 and runs its E-step; reading 12, the M-step's first, finds
  // the deadline passed, so the M-step returns its starting weights unchanged. Unchanged
  // weights must not read as "converged".
  options.deadline = clock.After(12);
  std::vector<double> theta;
  HiddenDataEmSummary summary;
  ASSERT_EQ(Run(options, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_LE(clock.ExpiredReadings(), 1);
  // The weights are those of the two complete EM iterations.
  HiddenDataEmOptions fixed = FixedWorkEm();
  fixed.max_iterations = 2;
  std::vector<double> rerun;
  ASSERT_EQ(Run(fixed, rerun, nullptr), Status::kOk);
  ExpectIdentical(theta, rerun);
}

TEST_F(DeadlineHiddenDataEm, ADeadlineInsideAnMStepKeepsThatMStepsBestPoint) {
  TickClock clock;
  HiddenDataEmOptions options = FixedWorkEm();
  // Reading 12 lets AEG iteration 1 of EM iteration 3 run; reading 13 stops the M-step there.
  options.deadline = clock.After(13);
  std::vector<double> theta;
  HiddenDataEmSummary summary;
  ASSERT_EQ(Run(options, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_LE(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(theta), -1);
  // Rebuild that M-step by hand: two complete EM iterations, the E-step under their policy, and
  // an M-step of one AEG iteration from their weights.
  HiddenDataEmOptions fixed = FixedWorkEm();
  fixed.max_iterations = 2;
  std::vector<double> rebuilt;
  ASSERT_EQ(Run(fixed, rebuilt, nullptr), Status::kOk);
  const MdpView mdp = s.p.mdp();
  EStepModel model;
  model.policy = s.em.maxent.Policy(mdp, kLength);
  EStepOutput out;
  out.stats = &s.em.stats;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *s.demos, model, s.em.e_step, out), Status::kOk);
  MaxEntOptions one = fixed.m_step;
  one.optimizer.max_iterations = 1;
  ASSERT_EQ(SolveMaxEnt(mdp, s.em.stats, one, s.em.maxent, rebuilt, nullptr), Status::kOk);
  ExpectIdentical(theta, rebuilt);
}

TEST_F(DeadlineHiddenDataEm, ARestartCutInsideAnEStepDoesNotDisplaceACompleteOne) {
  // Gibbs E-step of exactly 2 chains x 5 samples (no tolerance can end it), one reading each,
  // and the 4-iteration AEG M-step: 1 + 10 + 4 = 15 readings per EM iteration, 2 iterations per
  // restart, then 10 for the E-step at the restart's final weights. Restart 1 takes readings
  // 1-40; restart 2's first iteration 41-55; reading 56 opens its second, 57 is that E-step's
  // first sample and 58 stops it. Restart 2 has then run (its weights are its first
  // iteration's), but its entropy would come from one sample's statistics, so restart 1 stays
  // the kept solution.
  auto options_for = [](int restarts) {
    HiddenDataEmOptions options = FixedWorkEm();
    options.e_step = EStepMethod::kGibbs;
    options.gibbs.sampler = GibbsSampler::kGibbs;
    options.gibbs.tolerance = 0.0;
    options.gibbs.max_samples = 5;
    options.gibbs.steady_samples = 5;
    options.gibbs.max_chains = 2;
    options.max_iterations = 2;
    options.restarts = restarts;
    // With this seed restart 2's entropy from the one-sample statistics is the higher, so a
    // comparison on it would have kept the cut restart.
    options.seed = 2;
    return options;
  };
  TickClock clock;
  HiddenDataEmOptions options = options_for(2);
  options.deadline = clock.After(58);
  std::vector<double> theta;
  HiddenDataEmSummary summary;
  ASSERT_EQ(Run(options, theta, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(clock.reads, 58);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(summary.restarts_run, 2);
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_EQ(summary.best_restart, 0);
  std::vector<double> first;
  HiddenDataEmSummary first_summary;
  ASSERT_EQ(Run(options_for(1), first, &first_summary), Status::kOk);
  EXPECT_EQ(first_summary.iterations, 2);
  ExpectIdentical(theta, first);
  EXPECT_EQ(summary.best_entropy, first_summary.best_entropy);
}

TEST_F(DeadlineHiddenDataEm, SampledEStepsAndStochasticMStepsStopWithinOneReadingEach) {
  for (const EStepMethod e : {EStepMethod::kGibbs, EStepMethod::kForwardBackward}) {
    for (const int readings : {3, 40, 200}) {
      SCOPED_TRACE(::testing::Message() << "E-step " << static_cast<int>(e) << " readings " << readings);
      TickClock clock;
      HiddenDataEmOptions options;
      options.e_step = e;
      options.gibbs.sampler = GibbsSampler::kGibbs;
      options.m_step_method = e == EStepMethod::kGibbs ? MStepMethod::kFullDual : MStepMethod::kStochastic;
      options.stochastic.variant = StochasticMStep::kSgd;
      options.weight_tolerance = 0.0;
      options.max_iterations = 50;
      options.stochastic.iterations = 30;
      options.gibbs.max_samples = 50;
      options.deadline = clock.After(readings);
      std::vector<double> theta;
      HiddenDataEmSummary summary;
      ASSERT_EQ(Run(options, theta, &summary), Status::kOk);
      EXPECT_EQ(summary.termination, Termination::kDeadline);
      // The inner step that sees the deadline stops at once, and EM stops without reading the
      // clock again.
      EXPECT_EQ(clock.ExpiredReadings(), 1);
      EXPECT_EQ(FirstNonFinite(theta), -1);
    }
  }
}

/// The Gibbs E-step on every third step hidden, under a fixed soft policy.
class DeadlineGibbs : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(s.ok);
    HideEvery(*s.demos, 3, 1);
    pi = testing::SoftPolicy(s.p.mdp(), {0.4, -0.2, 0.9, -0.5}, kLength);
  }
  /// Runs the E-step; `counts` and `marginals` receive its feature counts and step marginals.
  Status Run(const GibbsOptions& options, std::vector<double>& counts, std::vector<double>& marginals,
             GibbsSummary* summary) {
    marginals.assign(kLength * s.p.mdp().sizes.rows(), 0.0);
    EStepModel model;
    model.policy = pi;
    EStepOutput out;
    out.stats = &s.stats;
    out.step_marginals = marginals;
    const Status status = ExpectationByGibbs(s.p.mdp(), *s.demos, model, options, s.em.gibbs, out, summary);
    counts.assign(s.stats.feature_counts.begin(), s.stats.feature_counts.end());
    return status;
  }
  LearningSetup s{14};
  std::vector<double> pi;
};

TEST_F(DeadlineGibbs, StopsAtASampleAndKeepsTheCompleteChains) {
  const MdpView mdp = s.p.mdp();
  // No tolerance: every chain runs its 10 samples.
  GibbsOptions base;
  base.tolerance = 0.0;
  base.max_samples = 10;
  base.steady_samples = 5;
  base.max_chains = 6;
  std::vector<double> counts, marginals, rerun_counts, rerun_marginals;
  {
    // Readings 1..30 are the samples of chains 1-3; reading 31 is chain 4's first.
    TickClock clock;
    GibbsOptions options = base;
    options.deadline = clock.After(31);
    GibbsSummary summary;
    ASSERT_EQ(Run(options, counts, marginals, &summary), Status::kOk);
    EXPECT_EQ(summary.termination, Termination::kDeadline);
    EXPECT_EQ(summary.samples, 30);
    EXPECT_EQ(summary.chains, 3);
    EXPECT_EQ(clock.ExpiredReadings(), 1);
    GibbsOptions fixed = base;
    fixed.max_chains = 3;
    ASSERT_EQ(Run(fixed, rerun_counts, rerun_marginals, nullptr), Status::kOk);
    ExpectIdentical(counts, rerun_counts);
    ExpectIdentical(marginals, rerun_marginals);
  }
  {
    // Inside chain 4: its 4 samples so far join the mean as a fourth chain.
    TickClock clock;
    GibbsOptions options = base;
    options.deadline = clock.After(35);
    GibbsSummary summary;
    ASSERT_EQ(Run(options, counts, marginals, &summary), Status::kOk);
    EXPECT_EQ(summary.termination, Termination::kDeadline);
    EXPECT_EQ(summary.samples, 34);
    EXPECT_EQ(summary.chains, 4);
    EXPECT_EQ(clock.ExpiredReadings(), 1);
    EXPECT_EQ(FirstNonFinite(counts), -1);
    for (int t = 0; t < kLength; ++t) {
      double total = 0.0;
      for (std::size_t r = 0; r < mdp.sizes.rows(); ++r) total += marginals[static_cast<std::size_t>(t) * mdp.sizes.rows() + r];
      EXPECT_NEAR(total, 1.0, 1e-12) << t;
    }
  }
}

TEST_F(DeadlineGibbs, GivenAPassedDeadlineKeepsItsStartingDrawAsOneSample) {
  const MdpView mdp = s.p.mdp();
  const testing::Demonstrations& demos = *s.demos;
  TickClock clock;
  GibbsOptions options;
  options.deadline = clock.After(1);  // the first reading, before the first kept sample, is past it
  GibbsSummary summary;
  std::vector<double> counts, marginals;
  ASSERT_EQ(Run(options, counts, marginals, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.samples, 1);
  EXPECT_EQ(summary.chains, 1);
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  // One complete sample: at every step each trajectory contributes its share (1 / trajectories)
  // to exactly one state-action pair, and observed pairs are where they were seen.
  const double share = 1.0 / static_cast<double>(demos.size());
  for (int t = 0; t < kLength; ++t) {
    double total = 0.0;
    for (std::size_t r = 0; r < mdp.sizes.rows(); ++r) {
      const double m = marginals[static_cast<std::size_t>(t) * mdp.sizes.rows() + r];
      total += m;
      const double shares = m / share;
      EXPECT_NEAR(shares, static_cast<double>(static_cast<long>(shares + 0.5)), 1e-9) << "t " << t << " row " << r;
    }
    EXPECT_NEAR(total, 1.0, 1e-12) << t;
  }
  for (std::int32_t i = 0; i < demos.size(); ++i) {
    const auto steps = demos.Trajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      if (!steps[t].state_observed() || !steps[t].action_observed()) continue;
      EXPECT_GE(marginals[t * mdp.sizes.rows() + mdp.Row(steps[t].state, steps[t].action)], share - 1e-12);
    }
  }
  EXPECT_EQ(FirstNonFinite(counts), -1);
}

TEST(Deadline, StochasticMStepKeepsTheLastCompleteUpdate) {
  LearningSetup s(15);
  ASSERT_TRUE(s.ok);
  const MdpView mdp = s.p.mdp();
  std::vector<double> uniform = UniformPolicy(mdp), marginals(kLength * mdp.sizes.rows());
  EStepModel model;
  model.policy = uniform;
  EStepOutput out;
  out.stats = &s.stats;
  out.step_marginals = marginals;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *s.demos, model, s.em.e_step, out), Status::kOk);
  for (const StochasticMStep variant : {StochasticMStep::kSgd, StochasticMStep::kSgdApprox, StochasticMStep::kSgdEmpirical}) {
    SCOPED_TRACE(::testing::Message() << "variant " << static_cast<int>(variant));
    TickClock clock;
    StochasticMStepOptions options;
    options.variant = variant;
    options.iterations = 1000;
    options.deadline = clock.After(26);
    std::vector<double> theta(4, 0.0);
    OptimizerSummary summary;
    ASSERT_EQ(SolveStochasticMStep(mdp, marginals, s.stats.entries(), kLength, options, s.em.maxent, s.em.stochastic, theta, &summary),
              Status::kOk);
    EXPECT_EQ(summary.termination, Termination::kDeadline);
    EXPECT_EQ(summary.iterations, 25);  // one reading per update
    EXPECT_EQ(clock.ExpiredReadings(), 1);
    EXPECT_EQ(FirstNonFinite(theta), -1);
    const std::vector<double> policy(s.em.maxent.Policy(mdp, kLength).begin(), s.em.maxent.Policy(mdp, kLength).end());
    StochasticMStepOptions fixed = options;
    fixed.deadline = Deadline{};
    fixed.iterations = summary.iterations;
    std::vector<double> rerun(4, 0.0);
    ASSERT_EQ(SolveStochasticMStep(mdp, marginals, s.stats.entries(), kLength, fixed, s.em.maxent, s.em.stochastic, rerun, nullptr),
              Status::kOk);
    ExpectIdentical(theta, rerun);
    ExpectIdentical<double>(policy, s.em.maxent.Policy(mdp, kLength));
  }
}

// ---- Transition learners ------------------------------------------------------------------------

TEST(Deadline, FeatureSolversKeepTheLastAcceptedIterate) {
  const auto program = dynamics_testing::MakeRandomProgram(8, 8, 6, 4);
  dynamics_testing::ArenaBuffer buffer(ExactFeatureSolverWorkspace::Bytes(8, 8) +
                                       BernsteinFeatureSolverWorkspace::Bytes(8, 8));
  ExactFeatureSolverWorkspace exact;
  BernsteinFeatureSolverWorkspace bernstein;
  ASSERT_EQ(exact.Create(buffer.arena, 8, 8), Status::kOk);
  ASSERT_EQ(bernstein.Create(buffer.arena, 8, 8), Status::kOk);
  for (const int readings : {2, 5, 9}) {
    SCOPED_TRACE(::testing::Message() << "readings " << readings);
    {
      TickClock clock;
      ExactFeatureSolverOptions options;
      options.deadline = clock.After(readings);
      std::vector<double> p(8), rerun(8);
      FeatureProbabilitySummary summary;
      ASSERT_EQ(SolveFeatureProbabilitiesExact(program.constraints, 8, options, exact, p, &summary), Status::kOk);
      EXPECT_EQ(summary.termination, Termination::kDeadline);
      // One reading per pass of the inner loop; a pass is an iteration or the end of a round.
      EXPECT_EQ(clock.ExpiredReadings(), 1);
      EXPECT_LE(summary.iterations, readings - 1);
      EXPECT_GE(summary.iterations, 1);
      EXPECT_EQ(FirstNonFinite(p), -1);
      ExactFeatureSolverOptions fixed;
      fixed.max_iterations = summary.iterations;
      FeatureProbabilitySummary rerun_summary;
      ASSERT_EQ(SolveFeatureProbabilitiesExact(program.constraints, 8, fixed, exact, rerun, &rerun_summary), Status::kOk);
      EXPECT_EQ(rerun_summary.iterations, summary.iterations);
      ExpectIdentical(p, rerun);
    }
    {
      TickClock clock;
      BernsteinFeatureSolverOptions options;
      options.deadline = clock.After(readings);
      std::vector<double> p(8), rerun(8);
      FeatureProbabilitySummary summary;
      ASSERT_EQ(SolveFeatureProbabilitiesBernstein(program.constraints, 8, options, bernstein, p, &summary),
                Status::kOk);
      EXPECT_EQ(summary.termination, Termination::kDeadline);
      EXPECT_EQ(clock.ExpiredReadings(), 1);
      EXPECT_LE(summary.iterations, readings - 1);
      EXPECT_EQ(FirstNonFinite(p), -1);
      for (const double x : p) {
        EXPECT_GE(x, 0.5);
        EXPECT_LE(x, 1.0);
      }
      BernsteinFeatureSolverOptions fixed;
      fixed.max_iterations = summary.iterations;
      ASSERT_EQ(SolveFeatureProbabilitiesBernstein(program.constraints, 8, fixed, bernstein, rerun, nullptr),
                Status::kOk);
      ExpectIdentical(p, rerun);
    }
  }
}

TEST(Deadline, DbnEmKeepsTheLastCompleteMStep) {
  StressSpec spec;
  spec.transitions = Transitions::kNearUniform;
  spec.states = 8;
  const RandomProblem p = MakeStressProblem(5, spec);
  const MdpView candidates = p.mdp();
  auto set = SampleUniform(candidates, 10, 20, 55);
  HideEvery(*set, 3, 1);
  dynamics_testing::ArenaBuffer buffer(DbnEmWorkspace::Bytes(candidates.sizes, 20));
  DbnEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, candidates.sizes, 20), Status::kOk);
  std::vector<double> learned(candidates.sizes.slots()), rerun(candidates.sizes.slots());
  TickClock clock;
  DbnEmOptions options;
  options.tolerance = 0.0;
  options.deadline = clock.After(6);
  DbnEmSummary summary;
  ASSERT_EQ(LearnTransitionsDbnEm(candidates, *set, {}, {}, options, w, learned, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.iterations, 5);  // one reading per EM iteration
  EXPECT_EQ(clock.ExpiredReadings(), 1);
  EXPECT_EQ(FirstNonFinite(learned), -1);
  DbnEmOptions fixed;
  fixed.tolerance = 0.0;
  fixed.max_iterations = summary.iterations;
  DbnEmSummary rerun_summary;
  ASSERT_EQ(LearnTransitionsDbnEm(candidates, *set, {}, {}, fixed, w, rerun, &rerun_summary), Status::kOk);
  ExpectIdentical(learned, rerun);
  EXPECT_EQ(summary.log_likelihood, rerun_summary.log_likelihood);
}

}  // namespace
}  // namespace irl::stress
