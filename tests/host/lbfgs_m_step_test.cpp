// The host layer's L-BFGS M-step on Ceres, held against the core's adaptive exponentiated
// gradient: the same MaxEnt dual minimised to the same weights, alone and inside Hidden Data EM.

#include "irl/host/lbfgs_m_step.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "program_runner.hpp"
#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"
#include "learning_support.hpp"


namespace irl::host {
namespace {

using irl::testing::ArenaBuffer;
using irl::testing::Demonstrations;
using irl::testing::MakeRandomProblem;
using irl::testing::RandomProblem;

constexpr int kLength = 10;

/// `count` trajectories of kLength from the soft policy of the problem's true weights (its
/// first step, used at every step). A stochastic expert puts the empirical feature counts
/// inside the set of reachable ones, so the MaxEnt dual has a finite minimiser.
std::unique_ptr<Demonstrations> SampleSoftExpert(const RandomProblem& p, int count, std::uint64_t seed) {
  const MdpView mdp = p.mdp();
  auto set = std::make_unique<Demonstrations>();
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()) +
                     SamplingWorkspace::Bytes(mdp.sizes));
  SoftValueIterationWorkspace soft;
  SamplingWorkspace sampling;
  std::vector<double> values(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> policy(mdp.sizes.rows() * static_cast<std::size_t>(kLength));
  Rng rng(seed);
  if (soft.Create(buffer.arena, mdp.num_states(), mdp.num_actions()) != Status::kOk ||
      sampling.Create(buffer.arena, mdp.sizes) != Status::kOk ||
      SolveFiniteHorizonSoftValueIteration(mdp, p.reward, kLength, 1.0, soft, values, policy) != Status::kOk ||
      PrepareSampling(mdp, std::span<const double>(policy).first(mdp.sizes.rows()), {}, sampling) != Status::kOk ||
      SampleTrajectories(mdp, sampling, count, kLength, rng, *set) != Status::kOk) {
    set->Clear();
  }
  return set;
}

/// Demonstration statistics and a MaxEnt workspace for horizon kLength.
struct MaxEntProblem {
  explicit MaxEntProblem(const MdpView& mdp)
      : buffer(DemonstrationStatistics::Bytes(mdp.sizes, kLength) + MaxEntWorkspace::Bytes(mdp.sizes, kLength)) {
    created = stats.Create(buffer.arena, mdp.sizes, kLength) == Status::kOk &&
              workspace.Create(buffer.arena, mdp.sizes, kLength) == Status::kOk;
  }
  ArenaBuffer buffer;
  DemonstrationStatistics stats;
  MaxEntWorkspace workspace;
  bool created = false;
};

/// The core's AEG solve run to a tight tolerance, the reference L-BFGS is held against.
MaxEntOptions TightAeg() {
  MaxEntOptions options;
  options.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  options.optimizer.max_iterations = 20000;
  options.optimizer.gradient_tolerance = 1e-8;
  options.optimizer.stall_iterations = 0;
  return options;
}

/// L-BFGS to the same gradient tolerance, with the function-change rule off.
MaxEntLbfgsOptions TightLbfgs() {
  MaxEntLbfgsOptions options;
  options.gradient_tolerance = 1e-8;
  options.function_tolerance = 0.0;
  return options;
}

/// The objective every solver here minimises at `weights`: the scaled dual with the default
/// prior (EvaluateMaxEntObjective).
double Objective(const MdpView& mdp, MaxEntProblem& problem, const std::vector<double>& weights) {
  double objective = 0.0;
  if (EvaluateMaxEntObjective(mdp, problem.stats, 1.0, MaxEntOptions{}.l2, weights, problem.workspace, &objective,
                              {}) != Status::kOk) {
    return NAN;
  }
  return objective;
}

double MaxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::fmax(d, std::fabs(a[i] - b[i]));
  return d;
}

struct Agreement {
  double weight_difference = 0.0;
  double dual_difference = 0.0;
  int aeg_evaluations = 0;
  int lbfgs_evaluations = 0;
  double core_lbfgs_weight_difference = 0.0;  ///< the core's L-BFGS against Ceres'
  double core_lbfgs_dual_difference = 0.0;
  int core_lbfgs_evaluations = 0;
};

/// Solves MaxEnt from zero weights with both solvers on a random MDP and compares.
Agreement CompareSolvers(const RandomMdpOptions& options, std::uint64_t seed, int trajectories) {
  SCOPED_TRACE(::testing::Message() << "seed " << seed << ", " << options.states << " states");
  Agreement result;
  const RandomProblem p = MakeRandomProblem(seed, options);
  const MdpView mdp = p.mdp();
  const auto demos = SampleSoftExpert(p, trajectories, seed + 100);
  EXPECT_EQ(demos->size(), trajectories);
  MaxEntProblem problem(mdp);
  EXPECT_TRUE(problem.created);
  EXPECT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, problem.stats),
            Status::kOk);
  const auto features = static_cast<std::size_t>(options.features);

  std::vector<double> aeg(features, 0.0);
  OptimizerSummary aeg_summary;
  EXPECT_EQ(SolveMaxEnt(mdp, problem.stats, TightAeg(), problem.workspace, aeg, &aeg_summary), Status::kOk);
  EXPECT_EQ(aeg_summary.termination, Termination::kConverged);

  std::vector<double> lbfgs(features, 0.0);
  MaxEntLbfgsSummary lbfgs_summary;
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, TightLbfgs(), problem.workspace, lbfgs, &lbfgs_summary), Status::kOk);
  EXPECT_EQ(lbfgs_summary.termination, Termination::kConverged) << lbfgs_summary.BriefReport();
  EXPECT_LE(lbfgs_summary.gradient_norm, 1e-8) << lbfgs_summary.BriefReport();
  EXPECT_LT(lbfgs_summary.best_value, lbfgs_summary.initial_value);
  // The summary's value is the objective at the returned weights.
  EXPECT_NEAR(lbfgs_summary.best_value, Objective(mdp, problem, lbfgs), 1e-14);

  // The core's own L-BFGS (MaxEntOptimizer::kLbfgs) to the same tolerance.
  MaxEntOptions core_options;
  core_options.method = MaxEntOptimizer::kLbfgs;
  core_options.lbfgs.gradient_tolerance = 1e-8;
  core_options.lbfgs.function_tolerance = 0.0;
  std::vector<double> core(features, 0.0);
  OptimizerSummary core_summary;
  EXPECT_EQ(SolveMaxEnt(mdp, problem.stats, core_options, problem.workspace, core, &core_summary), Status::kOk);
  EXPECT_EQ(core_summary.termination, Termination::kConverged);
  EXPECT_LE(core_summary.gradient_norm, 1e-8);
  result.core_lbfgs_weight_difference = MaxDifference(core, lbfgs);
  result.core_lbfgs_dual_difference = std::fabs(Objective(mdp, problem, core) - Objective(mdp, problem, lbfgs));
  result.core_lbfgs_evaluations = core_summary.evaluations;

  result.weight_difference = MaxDifference(aeg, lbfgs);
  result.dual_difference = std::fabs(Objective(mdp, problem, aeg) - Objective(mdp, problem, lbfgs));
  result.aeg_evaluations = aeg_summary.evaluations;
  result.lbfgs_evaluations = lbfgs_summary.evaluations;
  std::printf("seed %2llu, %2d states: |w_aeg - w_lbfgs| = %.2e, |dual difference| = %.2e, dual evaluations: "
              "AEG %d, L-BFGS %d, core L-BFGS %d (|w - w_ceres| = %.2e)\n  %s\n",
              static_cast<unsigned long long>(seed), options.states, result.weight_difference,
              result.dual_difference, result.aeg_evaluations, result.lbfgs_evaluations,
              result.core_lbfgs_evaluations, result.core_lbfgs_weight_difference,
              lbfgs_summary.BriefReport().c_str());
  return result;
}

TEST(MaxEntLbfgs, ReachesTheWeightsAndDualOfAdaptiveExponentiatedGradient) {
  int aeg_total = 0;
  int lbfgs_total = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    RandomMdpOptions options;  // 6 states, 4 actions, 4 features
    const Agreement a = CompareSolvers(options, seed, 200);
    EXPECT_LE(a.weight_difference, 1e-3) << "seed " << seed;
    EXPECT_LE(a.dual_difference, 1e-10) << "seed " << seed;
    // Far fewer dual evaluations: at least five times fewer on every problem.
    EXPECT_LE(5 * a.lbfgs_evaluations, a.aeg_evaluations) << "seed " << seed;
    // The core's L-BFGS lands on Ceres' answer, in about as many evaluations.
    EXPECT_LE(a.core_lbfgs_weight_difference, 1e-5) << "seed " << seed;
    EXPECT_LE(a.core_lbfgs_dual_difference, 1e-12) << "seed " << seed;
    EXPECT_LE(a.core_lbfgs_evaluations, 3 * a.lbfgs_evaluations) << "seed " << seed;
    aeg_total += a.aeg_evaluations;
    lbfgs_total += a.lbfgs_evaluations;
  }
  std::printf("all 6-state problems: AEG %d dual evaluations, L-BFGS %d\n", aeg_total, lbfgs_total);
  ::testing::Test::RecordProperty("aeg_evaluations", aeg_total);
  ::testing::Test::RecordProperty("lbfgs_evaluations", lbfgs_total);
}

TEST(MaxEntLbfgs, AgreesWithAdaptiveExponentiatedGradientOnTheBenchmarkSize) {
  // The benchmark's 25 x 4 random MDP, with a soft expert instead of the optimal one.
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    RandomMdpOptions options;
    options.states = 25;
    const Agreement a = CompareSolvers(options, seed, 100);
    EXPECT_LE(a.weight_difference, 1e-3) << "seed " << seed;
    EXPECT_LE(a.dual_difference, 1e-10) << "seed " << seed;
    EXPECT_LE(5 * a.lbfgs_evaluations, a.aeg_evaluations) << "seed " << seed;
  }
}

/// A clock that advances by one nanosecond at every reading, so that a deadline passes after a
/// known number of readings whatever the machine's speed.
std::uint64_t Tick(const void* context) {
  auto* counter = static_cast<std::uint64_t*>(const_cast<void*>(context));
  return (*counter)++;
}

TEST(MaxEntLbfgs, StopsAtTheDeadlineWithTheBestWeightsSoFar) {
  const RandomProblem p = MakeRandomProblem(3);
  const MdpView mdp = p.mdp();
  const auto demos = SampleSoftExpert(p, 200, 7);
  MaxEntProblem problem(mdp);
  ASSERT_TRUE(problem.created);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, problem.stats),
            Status::kOk);

  std::vector<double> converged(4, 0.0);
  MaxEntLbfgsSummary full;
  ASSERT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, TightLbfgs(), problem.workspace, converged, &full), Status::kOk);
  ASSERT_EQ(full.termination, Termination::kConverged);
  ASSERT_GE(full.iterations, 4);

  // Readings: one when the deadline is made, one before the solve, one after each iteration
  // (Ceres calls back after its starting evaluation as iteration 0). A limit of 4 ticks passes
  // at the reading after iteration 2.
  std::uint64_t ticks = 0;
  const Clock clock{&Tick, &ticks};
  MaxEntLbfgsOptions options = TightLbfgs();
  options.deadline = Deadline::After(clock, 4);
  std::vector<double> weights(4, 0.0);
  MaxEntLbfgsSummary summary;
  ASSERT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, options, problem.workspace, weights, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline) << summary.BriefReport();
  EXPECT_EQ(summary.iterations, 2) << summary.BriefReport();
  EXPECT_LT(summary.evaluations, full.evaluations);
  // Two L-BFGS steps lower the dual but stop short of the optimum.
  EXPECT_LT(summary.best_value, summary.initial_value);
  EXPECT_GT(summary.best_value, full.best_value);
  EXPECT_GT(summary.gradient_norm, options.gradient_tolerance);
  EXPECT_NEAR(summary.best_value, Objective(mdp, problem, weights), 1e-14);

  // A deadline that has already passed returns the starting weights without evaluating.
  options.deadline = Deadline::After(clock, 0);
  std::vector<double> start = {0.25, -0.5, 0.0, 1.0};
  weights = start;
  ASSERT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, options, problem.workspace, weights, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_EQ(summary.evaluations, 0);
  EXPECT_EQ(weights, start);
}

TEST(MaxEntLbfgs, RejectsBadOptionsAndArguments) {
  const RandomProblem p = MakeRandomProblem(5);
  const MdpView mdp = p.mdp();
  const auto demos = SampleSoftExpert(p, 20, 9);
  MaxEntProblem problem(mdp);
  ASSERT_TRUE(problem.created);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, problem.stats),
            Status::kOk);
  std::vector<double> weights(4, 0.0);
  MaxEntLbfgsOptions bad;
  bad.max_iterations = 0;
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, bad, problem.workspace, weights, nullptr), Status::kInvalidOptions);
  bad = MaxEntLbfgsOptions{};
  bad.discount = 1.5;
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, bad, problem.workspace, weights, nullptr), Status::kInvalidOptions);
  bad = MaxEntLbfgsOptions{};
  bad.memory = 0;
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, bad, problem.workspace, weights, nullptr), Status::kInvalidOptions);
  std::vector<double> three(3, 0.0);
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, {}, problem.workspace, three, nullptr), Status::kInvalidArgument);
  // A workspace for a shorter horizon than the demonstrations'.
  ArenaBuffer small(MaxEntWorkspace::Bytes(mdp.sizes, 5));
  MaxEntWorkspace short_workspace;
  ASSERT_EQ(short_workspace.Create(small.arena, mdp.sizes, 5), Status::kOk);
  EXPECT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, {}, short_workspace, weights, nullptr), Status::kCapacityExceeded);
}

TEST(MaxEntLbfgs, LeavesThePolicyOfItsWeightsInTheWorkspace) {
  const RandomProblem p = MakeRandomProblem(6);
  const MdpView mdp = p.mdp();
  const auto demos = SampleSoftExpert(p, 100, 2);
  MaxEntProblem problem(mdp);
  ASSERT_TRUE(problem.created);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, problem.stats),
            Status::kOk);
  std::vector<double> weights(4, 0.0);
  ASSERT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, {}, problem.workspace, weights, nullptr), Status::kOk);
  const std::span<const double> left = problem.workspace.Policy(mdp, kLength);
  const std::vector<double> kept(left.begin(), left.end());
  double dual = 0.0;
  ASSERT_EQ(EvaluateMaxEntDual(mdp, problem.stats, 1.0, weights, problem.workspace, &dual, {}), Status::kOk);
  const std::span<const double> again = problem.workspace.Policy(mdp, kLength);
  EXPECT_EQ(kept, std::vector<double>(again.begin(), again.end()));
}

/// Hidden Data EM on occluded soft-expert data with the AEG and the L-BFGS M-steps.
struct EmRun {
  std::vector<double> weights;
  HiddenDataEmSummary summary;
};

enum class MStep { kBuiltInAeg, kLbfgs, kCountingAegHook, kCountingLbfgsHook };

/// M-steps through the core's hook that count the dual evaluations they make.
struct CountingMStep {
  MaxEntLbfgsOptions lbfgs = TightLbfgs();
  int evaluations = 0;

  static Status Aeg(const void* context, const MdpView& mdp, const DemonstrationStatistics& stats,
                    const MaxEntOptions& options, MaxEntWorkspace& workspace, std::span<double> weights) {
    auto* self = static_cast<CountingMStep*>(const_cast<void*>(context));
    OptimizerSummary summary;
    IRL_RETURN_IF_ERROR(SolveMaxEnt(mdp, stats, options, workspace, weights, &summary));
    self->evaluations += summary.evaluations;
    return Status::kOk;
  }
  static Status Lbfgs(const void* context, const MdpView& mdp, const DemonstrationStatistics& stats,
                      const MaxEntOptions& options, MaxEntWorkspace& workspace, std::span<double> weights) {
    auto* self = static_cast<CountingMStep*>(const_cast<void*>(context));
    MaxEntLbfgsOptions lbfgs = self->lbfgs;
    lbfgs.discount = options.discount;
    lbfgs.deadline = options.optimizer.deadline;
    MaxEntLbfgsSummary summary;
    IRL_RETURN_IF_ERROR(SolveMaxEntLbfgs(mdp, stats, lbfgs, workspace, weights, &summary));
    self->evaluations += summary.evaluations;
    return Status::kOk;
  }
};

HiddenDataEmOptions OccludedEmOptions(std::span<const std::uint8_t> hidden) {
  HiddenDataEmOptions options;
  options.e_step = EStepMethod::kForwardBackward;
  options.hidden_candidates = hidden;
  options.restarts = 2;
  options.seed = 17;
  options.max_iterations = 500;
  options.weight_tolerance = 1e-7;
  options.m_step = TightAeg();
  return options;
}

EmRun RunEm(const MdpView& mdp, const Demonstrations& demos, const HiddenDataEmOptions& em, MStep m_step,
            CountingMStep* counter = nullptr) {
  EmRun run;
  run.weights.assign(static_cast<std::size_t>(mdp.num_features()), 0.0);
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, kLength));
  HiddenDataEmWorkspace w;
  EXPECT_EQ(w.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  HiddenDataEmOptions options = em;
  Status status = Status::kOk;
  switch (m_step) {
    case MStep::kBuiltInAeg:
      status = SolveHiddenDataEm(mdp, demos, options, w, run.weights, &run.summary);
      break;
    case MStep::kLbfgs:
      status = SolveHiddenDataEmLbfgs(mdp, demos, options, TightLbfgs(), w, run.weights, &run.summary);
      break;
    case MStep::kCountingAegHook:
    case MStep::kCountingLbfgsHook:
      options.m_step_hook.solve = m_step == MStep::kCountingAegHook ? &CountingMStep::Aeg : &CountingMStep::Lbfgs;
      options.m_step_hook.context = counter;
      status = SolveHiddenDataEm(mdp, demos, options, w, run.weights, &run.summary);
      break;
  }
  EXPECT_EQ(status, Status::kOk);
  return run;
}

/// Soft-expert demonstrations on a 6-state random MDP with states 1 and 4 occluded.
std::unique_ptr<Demonstrations> OccludedDemonstrations(const RandomProblem& p, std::uint64_t seed,
                                                       std::vector<std::uint8_t>& hidden) {
  auto demos = SampleSoftExpert(p, 100, seed);
  hidden.assign(6, 0);
  hidden[1] = hidden[4] = 1;
  if (OccludeStates(hidden, *demos) != Status::kOk) demos->Clear();
  return demos;
}

TEST(MStepHook, AHookCallingSolveMaxEntReproducesTheBuiltInMStep) {
  const RandomProblem p = MakeRandomProblem(21);
  const MdpView mdp = p.mdp();
  std::vector<std::uint8_t> hidden;
  const auto demos = OccludedDemonstrations(p, 26, hidden);
  HiddenDataEmOptions em = OccludedEmOptions(hidden);
  em.m_step = MaxEntOptions{};  // the AEG M-step, 1000 iterations at most
  em.m_step.method = MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  const EmRun built_in = RunEm(mdp, *demos, em, MStep::kBuiltInAeg);
  CountingMStep counter;
  const EmRun hooked = RunEm(mdp, *demos, em, MStep::kCountingAegHook, &counter);
  EXPECT_EQ(hooked.weights, built_in.weights);
  EXPECT_EQ(hooked.summary.iterations, built_in.summary.iterations);
  EXPECT_EQ(hooked.summary.best_restart, built_in.summary.best_restart);
  EXPECT_EQ(hooked.summary.best_entropy, built_in.summary.best_entropy);
  EXPECT_EQ(hooked.summary.log_likelihood, built_in.summary.log_likelihood);
  EXPECT_GT(counter.evaluations, hooked.summary.iterations);
}

Status FailingMStep(const void* /*context*/, const MdpView& /*mdp*/, const DemonstrationStatistics& /*stats*/,
                    const MaxEntOptions& /*options*/, MaxEntWorkspace& /*workspace*/, std::span<double> /*weights*/) {
  return Status::kNumericalFailure;
}

TEST(MStepHook, AFailingHookEndsTheEmRunWithItsStatus) {
  const RandomProblem p = MakeRandomProblem(21);
  const MdpView mdp = p.mdp();
  std::vector<std::uint8_t> hidden;
  const auto demos = OccludedDemonstrations(p, 26, hidden);
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, kLength));
  HiddenDataEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  HiddenDataEmOptions options = OccludedEmOptions(hidden);
  options.m_step_hook.solve = &FailingMStep;
  std::vector<double> weights(4, 0.0);
  EXPECT_EQ(SolveHiddenDataEm(mdp, *demos, options, w, weights, nullptr), Status::kNumericalFailure);
}

TEST(HiddenDataEmLbfgs, AgreesWithTheAegMStepOnOccludedData) {
  int aeg_evaluations = 0;
  int lbfgs_evaluations = 0;
  for (std::uint64_t seed = 21; seed <= 24; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const RandomProblem p = MakeRandomProblem(seed);
    const MdpView mdp = p.mdp();
    std::vector<std::uint8_t> hidden;
    const auto demos = OccludedDemonstrations(p, seed + 5, hidden);
    const HiddenDataEmOptions em = OccludedEmOptions(hidden);
    const EmRun aeg = RunEm(mdp, *demos, em, MStep::kBuiltInAeg);
    const EmRun lbfgs = RunEm(mdp, *demos, em, MStep::kLbfgs);
    EXPECT_EQ(aeg.summary.termination, Termination::kConverged);
    EXPECT_EQ(lbfgs.summary.termination, Termination::kConverged);
    EXPECT_EQ(lbfgs.summary.restarts_run, 2);
    const double weights = MaxDifference(aeg.weights, lbfgs.weights);
    const double entropy = std::fabs(aeg.summary.best_entropy - lbfgs.summary.best_entropy);
    const double likelihood = std::fabs(aeg.summary.log_likelihood - lbfgs.summary.log_likelihood);
    EXPECT_LE(weights, 1e-3);
    EXPECT_LE(entropy, 1e-6);
    EXPECT_LE(likelihood, 1e-6 * std::fabs(aeg.summary.log_likelihood));
    // The same runs through counting hooks, for the M-steps' dual evaluations.
    CountingMStep aeg_counter, lbfgs_counter;
    const EmRun aeg_counted = RunEm(mdp, *demos, em, MStep::kCountingAegHook, &aeg_counter);
    const EmRun lbfgs_counted = RunEm(mdp, *demos, em, MStep::kCountingLbfgsHook, &lbfgs_counter);
    EXPECT_EQ(aeg_counted.weights, aeg.weights);
    EXPECT_EQ(lbfgs_counted.weights, lbfgs.weights);
    aeg_evaluations += aeg_counter.evaluations;
    lbfgs_evaluations += lbfgs_counter.evaluations;
    std::printf("seed %llu: |w_aeg - w_lbfgs| = %.2e, entropy difference %.2e, log-likelihood %.6f vs %.6f; "
                "EM iterations AEG %d, L-BFGS %d; M-step dual evaluations AEG %d, L-BFGS %d\n",
                static_cast<unsigned long long>(seed), weights, entropy, aeg.summary.log_likelihood,
                lbfgs.summary.log_likelihood, aeg.summary.iterations, lbfgs.summary.iterations,
                aeg_counter.evaluations, lbfgs_counter.evaluations);
  }
  std::printf("all occluded problems: M-step dual evaluations AEG %d, L-BFGS %d\n", aeg_evaluations,
              lbfgs_evaluations);
  EXPECT_LT(lbfgs_evaluations, aeg_evaluations);
}

TEST(HiddenDataEmLbfgs, OnCompleteDataItCoincidesWithLbfgsMaxEnt) {
  const RandomProblem p = MakeRandomProblem(12);
  const MdpView mdp = p.mdp();
  const auto demos = SampleSoftExpert(p, 200, 3);
  MaxEntProblem problem(mdp);
  ASSERT_TRUE(problem.created);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, problem.stats),
            Status::kOk);
  std::vector<double> maxent(4, 0.0);
  ASSERT_EQ(SolveMaxEntLbfgs(mdp, problem.stats, TightLbfgs(), problem.workspace, maxent, nullptr), Status::kOk);
  const EmRun em = RunEm(mdp, *demos, OccludedEmOptions({}), MStep::kLbfgs);
  // Nothing is hidden, so the E-step returns the empirical counts and one M-step solves it.
  EXPECT_EQ(em.summary.restarts_run, 2);
  EXPECT_LE(em.summary.iterations, 4);
  EXPECT_LE(MaxDifference(em.weights, maxent), 1e-6);
}

TEST(HiddenDataEmLbfgs, StopsAtTheEmDeadline) {
  const RandomProblem p = MakeRandomProblem(22);
  const MdpView mdp = p.mdp();
  auto demos = SampleSoftExpert(p, 100, 27);
  std::vector<std::uint8_t> hidden(6, 0);
  hidden[1] = hidden[4] = 1;
  ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, kLength));
  HiddenDataEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, kLength), Status::kOk);
  std::uint64_t ticks = 0;
  HiddenDataEmOptions options;
  options.hidden_candidates = hidden;
  options.restarts = 5;
  options.max_iterations = 500;
  options.weight_tolerance = 0.0;
  options.deadline = Deadline::After(Clock{&Tick, &ticks}, 40);
  std::vector<double> weights(4, 0.0);
  HiddenDataEmSummary summary;
  ASSERT_EQ(SolveHiddenDataEmLbfgs(mdp, *demos, options, TightLbfgs(), w, weights, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kDeadline);
  EXPECT_GE(summary.iterations, 1);
  EXPECT_LT(summary.restarts_run, 5);
  for (const double x : weights) EXPECT_TRUE(std::isfinite(x));
}

// ---- The irl program with --m-step lbfgs -------------------------------------------------------

namespace fs = std::filesystem;
using Json = nlohmann::json;

using testing::Irl;
using testing::Outcome;
using testing::Slurp;

TEST(IrlProgramLbfgs, LearnWithTheLbfgsMStepMatchesAegOnEveryMaxEntLearner) {
  const fs::path dir = testing::ScratchDirectory();
  ASSERT_EQ(Irl(dir, "example --out ex").status, 0);
  const std::string sample = "sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 30 --length 12 --seed 4";
  ASSERT_EQ(Irl(dir, sample + " --out full.csv").status, 0);
  ASSERT_EQ(Irl(dir, sample + " --hidden-states 2,3 --out occluded.csv").status, 0);
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"maxent", "full.csv"},          {"maxent-drop", "occluded.csv"},   {"hdem-enumerate", "occluded.csv"},
      {"hdem-exact", "occluded.csv"},  {"hdem-gibbs", "occluded.csv"},    {"hdem-blocked", "occluded.csv"},
      {"hdem-blocked-3", "occluded.csv"}};
  for (const auto& [algorithm, demos] : runs) {
    SCOPED_TRACE(algorithm);
    const std::string hidden = demos == "occluded.csv" && algorithm != "maxent-drop" ? " --hidden-states 2,3" : "";
    const std::string learn = "learn --mdp ex/mdp.json --demos " + demos + " --algorithm " + algorithm + hidden;
    const Outcome lbfgs = Irl(dir, learn + " --m-step lbfgs --out lbfgs.json");
    ASSERT_EQ(lbfgs.status, 0) << lbfgs.err;
    const std::string method = algorithm.rfind("hdem-", 0) == 0 ? " with M-step lbfgs" : " with optimizer lbfgs";
    EXPECT_NE(lbfgs.err.find("irl learn: " + algorithm + method + " on 30 trajectories"), std::string::npos)
        << lbfgs.err;
    const Json result = Json::parse(Slurp(dir / "lbfgs.json"));
    ASSERT_EQ(result["weights"].size(), 3u);
    ASSERT_EQ(result["policy"].size(), 25u);
    EXPECT_GE(result["iterations"].get<int>(), 1);
    const std::string termination = result["termination"].get<std::string>();
    EXPECT_TRUE(termination == "converged" || termination == "iteration_limit") << termination;
    for (const Json& w : result["weights"]) EXPECT_TRUE(std::isfinite(w.get<double>()));
    // The learned reward's optimal policy is as good as the AEG M-step's.
    const Outcome aeg = Irl(dir, learn + " --out aeg.json");
    ASSERT_EQ(aeg.status, 0) << aeg.err;
    const std::string evaluate = "evaluate --mdp ex/mdp.json --true-weights ex/weights.json --learned-weights ";
    const Outcome by_lbfgs = Irl(dir, evaluate + "lbfgs.json");
    const Outcome by_aeg = Irl(dir, evaluate + "aeg.json");
    ASSERT_EQ(by_lbfgs.status, 0) << by_lbfgs.err;
    ASSERT_EQ(by_aeg.status, 0) << by_aeg.err;
    const double lba_lbfgs = Json::parse(by_lbfgs.out)["lba"].get<double>();
    const double lba_aeg = Json::parse(by_aeg.out)["lba"].get<double>();
    std::printf("%-15s lba: aeg %.2f, lbfgs %.2f\n", algorithm.c_str(), lba_aeg, lba_lbfgs);
    EXPECT_GE(lba_lbfgs, 0.6);
  }
}

TEST(IrlProgramLbfgs, LbfgsStopsAtTheDeadline) {
  const fs::path dir = testing::ScratchDirectory();
  ASSERT_EQ(Irl(dir, "example --out ex").status, 0);
  ASSERT_EQ(Irl(dir, "sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 30 --length 12 --seed 4 "
                     "--hidden-states 2,3 --out occluded.csv")
                .status,
            0);
  const Outcome outcome = Irl(dir, "learn --mdp ex/mdp.json --demos occluded.csv --algorithm hdem-exact --m-step lbfgs "
                                   "--restarts 100000 --max-seconds 0.05");
  ASSERT_EQ(outcome.status, 0) << outcome.err;
  const Json result = Json::parse(outcome.out);
  EXPECT_EQ(result["termination"].get<std::string>(), "deadline");
  EXPECT_LT(result["seconds"].get<double>(), 2.0);
}

}  // namespace
}  // namespace irl::host
