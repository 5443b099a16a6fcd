#include "irl/learning/e_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "irl/learning/hidden_data_em.hpp"
#include "learning_support.hpp"

namespace irl {
namespace {

using testing::ArenaBuffer;
using testing::MakeRandomProblem;
using testing::SampleExpert;
using testing::SoftPolicy;

/// Hides state and action, or only the action, at random steps.
void HideAtRandom(testing::Demonstrations& set, double rate, std::uint64_t seed) {
  Rng rng(seed);
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (Step& x : set.MutableTrajectory(i)) {
      const double u = rng.NextDouble();
      if (u < rate / 2) {
        x = Step{};
      } else if (u < rate) {
        x.action = kHidden;
      }
    }
  }
}

struct Outputs {
  std::vector<double> counts, start, marginals;
  double log_likelihood = 0.0;
};

TEST(EStep, ForwardBackwardAgreesWithEnumeration) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto p = MakeRandomProblem(seed);
    const MdpView mdp = p.mdp();
    auto demos = SampleExpert(p, 4, 5, seed + 7);
    HideAtRandom(*demos, 0.5, seed + 11);
    const std::vector<double> pi = SoftPolicy(mdp, {0.5, -0.3, 0.8, 0.1}, 5);
    ASSERT_FALSE(pi.empty());
    Outputs results[2];
    for (int method = 0; method < 2; ++method) {
      ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 5) + DemonstrationStatistics::Bytes(mdp.sizes, 5));
      EStepWorkspace w;
      DemonstrationStatistics stats;
      ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 5), Status::kOk);
      ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 5), Status::kOk);
      std::vector<double> marginals(5 * mdp.sizes.rows());
      EStepModel model;
      model.policy = pi;
      model.discount = 0.9;
      EStepOutput out;
      out.stats = &stats;
      out.step_marginals = marginals;
      const Status s = method == 0 ? ExpectationByEnumeration(mdp, *demos, model, 10000000, w, out)
                                   : ExpectationByForwardBackward(mdp, *demos, model, w, out);
      ASSERT_EQ(s, Status::kOk);
      results[method].counts.assign(stats.feature_counts.begin(), stats.feature_counts.end());
      results[method].start.assign(stats.start.begin(), stats.start.end());
      results[method].marginals = marginals;
      results[method].log_likelihood = out.log_likelihood;
    }
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(results[0].counts[k], results[1].counts[k], 1e-12);
    for (std::size_t s = 0; s < 6; ++s) EXPECT_NEAR(results[0].start[s], results[1].start[s], 1e-12);
    for (std::size_t i = 0; i < results[0].marginals.size(); ++i) {
      EXPECT_NEAR(results[0].marginals[i], results[1].marginals[i], 1e-12);
    }
    EXPECT_NEAR(results[0].log_likelihood, results[1].log_likelihood, 1e-10);
    EXPECT_LT(results[0].log_likelihood, 0.0);
  }
}

TEST(EStep, WithNothingHiddenItEqualsTheEmpiricalCounts) {
  auto p = MakeRandomProblem(3);
  const MdpView mdp = p.mdp();
  auto demos = SampleExpert(p, 30, 8, 5);
  const std::vector<double> pi = SoftPolicy(mdp, {1.0, 0.0, -1.0, 0.5}, 8);
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 8) + 2 * DemonstrationStatistics::Bytes(mdp.sizes, 8));
  EStepWorkspace w;
  DemonstrationStatistics expected, empirical;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 8), Status::kOk);
  ASSERT_EQ(expected.Create(buffer.arena, mdp.sizes, 8), Status::kOk);
  ASSERT_EQ(empirical.Create(buffer.arena, mdp.sizes, 8), Status::kOk);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, empirical), Status::kOk);
  EStepModel model;
  model.policy = pi;
  EStepOutput out;
  out.stats = &expected;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, w, out), Status::kOk);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(expected.feature_counts[k], empirical.feature_counts[k], 1e-12);
  for (std::size_t s = 0; s < 6; ++s) EXPECT_NEAR(expected.start[s], empirical.start[s], 1e-12);
  EXPECT_EQ(expected.horizon, empirical.horizon);
}

TEST(EStep, HiddenCandidatesConfineTheHiddenStates) {
  auto p = MakeRandomProblem(4);
  const MdpView mdp = p.mdp();
  auto demos = SampleExpert(p, 10, 6, 9);
  std::vector<std::uint8_t> hidden(6, 0);
  hidden[2] = hidden[5] = 1;
  ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
  const std::vector<double> pi = SoftPolicy(mdp, {0.2, 0.2, 0.2, 0.2}, 6);
  ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 6) + DemonstrationStatistics::Bytes(mdp.sizes, 6));
  EStepWorkspace w;
  DemonstrationStatistics stats;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 6), Status::kOk);
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 6), Status::kOk);
  std::vector<double> marginals(6 * mdp.sizes.rows());
  EStepModel model;
  model.policy = pi;
  model.hidden_candidates = hidden;
  EStepOutput out;
  out.stats = &stats;
  out.step_marginals = marginals;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, w, out), Status::kOk);
  double outside = 0.0, inside = 0.0;
  for (std::size_t t = 0; t < 6; ++t) {
    for (int s = 0; s < 6; ++s) {
      for (int a = 0; a < 4; ++a) {
        const double m = marginals[t * 24 + mdp.Row(s, a)];
        (hidden[static_cast<std::size_t>(s)] ? inside : outside) += m;
      }
    }
  }
  // Each step's marginals sum to 1 (averaged over trajectories), so the total is the horizon,
  // and the mass on states 2 and 5 is exactly the share of hidden steps: hidden steps can only
  // be there, and visible steps never are (those states are occluded in every trajectory).
  int hidden_steps = 0;
  for (std::int32_t i = 0; i < demos->size(); ++i) {
    for (const Step& x : demos->Trajectory(i)) hidden_steps += x.state_observed() ? 0 : 1;
  }
  EXPECT_NEAR(inside, hidden_steps / 10.0, 1e-12);
  EXPECT_NEAR(inside + outside, 6.0, 1e-12);
}

TEST(HiddenDataEm, OnCompleteDataItCoincidesWithMaxEnt) {
  auto p = MakeRandomProblem(12);
  const MdpView mdp = p.mdp();
  // A stochastic expert (the soft policy of the true weights), so the MaxEnt optimum is finite.
  const std::vector<double> expert = SoftPolicy(mdp, p.weights, 10);
  ArenaBuffer buffer(1 << 20);
  SamplingWorkspace sw;
  ASSERT_EQ(sw.Create(buffer.arena, mdp.sizes), Status::kOk);
  ASSERT_EQ(PrepareSampling(mdp, std::span<const double>(expert).first(24), {}, sw), Status::kOk);
  auto demos = std::make_unique<testing::Demonstrations>();
  Rng rng(3);
  ASSERT_EQ(SampleTrajectories(mdp, sw, 200, 10, rng, *demos), Status::kOk);

  DemonstrationStatistics stats;
  MaxEntWorkspace mw;
  ASSERT_EQ(stats.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(mw.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  ASSERT_EQ(ComputeDemonstrationStatistics(mdp, *demos, HiddenSteps::kRequireComplete, 1.0, stats), Status::kOk);
  std::vector<double> maxent(4, 0.0);
  MaxEntOptions mo;
  mo.optimizer.max_iterations = 4000;
  mo.optimizer.gradient_tolerance = 1e-7;
  ASSERT_EQ(SolveMaxEnt(mdp, stats, mo, mw, maxent, nullptr), Status::kOk);

  HiddenDataEmWorkspace hw;
  ASSERT_EQ(hw.Create(buffer.arena, mdp.sizes, 10), Status::kOk);
  HiddenDataEmOptions ho;
  ho.restarts = 2;
  ho.m_step = mo;
  std::vector<double> em(4);
  HiddenDataEmSummary summary;
  ASSERT_EQ(SolveHiddenDataEm(mdp, *demos, ho, hw, em, &summary), Status::kOk);
  // Nothing is hidden, so EM solves MaxEnt IRL's program once (restarts cannot help a convex
  // program) and gives MaxEnt IRL's weights to the bit.
  EXPECT_EQ(summary.restarts_run, 1);
  EXPECT_EQ(em, maxent);
  // With one action hidden (the last of one trajectory, which nothing later depends on) the
  // full EM loop runs from random restarts and converges to nearly the same optimum.
  FixedTrajectories<512, 20000> with_hidden_cell;
  for (std::int32_t i = 0; i < demos->size(); ++i) {
    ASSERT_EQ(with_hidden_cell.Begin(), Status::kOk);
    for (const Step& x : demos->Trajectory(i)) ASSERT_EQ(with_hidden_cell.Append(x), Status::kOk);
  }
  with_hidden_cell.MutableTrajectory(0).back().action = kHidden;
  ASSERT_EQ(SolveHiddenDataEm(mdp, with_hidden_cell, ho, hw, em, &summary), Status::kOk);
  EXPECT_EQ(summary.restarts_run, 2);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(em[k], maxent[k], 2e-2) << k;
    // 200 soft-expert trajectories pin the weights near the truth.
    EXPECT_NEAR(maxent[k], p.weights[k], 0.35) << k;
  }
}

}  // namespace
}  // namespace irl

namespace irl {
namespace {

TEST(HiddenDataEm, SampledAndExactEStepsLearnTheSameBehaviourUnderOcclusion) {
  int agree = 0;
  const int trials = 5;
  for (std::uint64_t seed = 1; seed <= trials; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto p = testing::MakeRandomProblem(seed + 40);
    const MdpView mdp = p.mdp();
    auto demos = testing::SampleExpert(p, 10, 10, seed + 60);
    std::vector<std::uint8_t> hidden(6, 0);
    hidden[1] = hidden[4] = 1;
    ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
    std::vector<std::int32_t> policies[2];
    for (int method = 0; method < 2; ++method) {
      testing::ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, 10, demos->total_steps(), 3));
      HiddenDataEmWorkspace w;
      ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 10, demos->total_steps(), 3), Status::kOk);
      HiddenDataEmOptions options;
      options.e_step = method == 0 ? EStepMethod::kForwardBackward : EStepMethod::kGibbs;
      options.gibbs.sampler = GibbsSampler::kBlocked;
      options.hidden_candidates = hidden;
      options.max_iterations = 15;
      options.gibbs.max_chains = 20;
      options.gibbs.max_samples = 200;
      std::vector<double> theta(4);
      HiddenDataEmSummary summary;
      ASSERT_EQ(SolveHiddenDataEm(mdp, *demos, options, w, theta, &summary), Status::kOk);
      EXPECT_GE(summary.iterations, 1);
      // The learned reward's optimal policy.
      testing::ArenaBuffer vb(ValueIterationWorkspace::Bytes(6));
      ValueIterationWorkspace vw;
      ASSERT_EQ(vw.Create(vb.arena, 6), Status::kOk);
      std::vector<double> reward(24), v(6);
      policies[method].resize(6);
      ASSERT_EQ(ComputeReward(mdp, theta, reward), Status::kOk);
      ASSERT_EQ(SolveValueIteration(mdp, reward, {}, vw, v, policies[method], nullptr), Status::kOk);
    }
    int same = 0;
    for (int s = 0; s < 6; ++s) same += policies[0][static_cast<std::size_t>(s)] == policies[1][static_cast<std::size_t>(s)] ? 1 : 0;
    agree += same >= 5 ? 1 : 0;
  }
  EXPECT_GE(agree, 4);
}

}  // namespace
}  // namespace irl

namespace irl {
namespace {

// A scripted M-step for two restarts of `calls_per_restart` EM iterations at most. Restart
// `settling` gets its weights back unchanged, so it converges at its first iteration; the other
// restart's weights are set to 0 and to 0.5 e_0 by turns (0 last, after an odd number of
// iterations), so they never settle and it runs out of iterations. EM calls the M-step once per
// iteration, so the calls tell the restarts apart: restart 0 makes 1 call if it settles and
// `calls_per_restart` if not.
struct ScriptedMStep {
  int settling = 0;
  int calls_per_restart = 3;
  mutable int calls = 0;

  static Status Solve(const void* context, const MdpView&, const DemonstrationStatistics&, const MaxEntOptions&,
                      MaxEntWorkspace&, std::span<double> weights) {
    const auto* self = static_cast<const ScriptedMStep*>(context);
    const int call = ++self->calls;
    const int restart0_calls = self->settling == 0 ? 1 : self->calls_per_restart;
    const int restart = call <= restart0_calls ? 0 : 1;
    if (restart == self->settling) return Status::kOk;
    const int k = restart == 0 ? call : call - restart0_calls;  // 1, 2, 3, ...
    for (double& x : weights) x = 0.0;
    if (k % 2 == 0) weights[0] = 0.5;
    return Status::kOk;
  }
};

/// Records what EmIterationObserver is told.
struct ObservedIterations {
  std::vector<int> restart, iteration;
  std::vector<double> change;
  static void Notify(void* context, int restart, int iteration, double change) {
    auto* self = static_cast<ObservedIterations*>(context);
    self->restart.push_back(restart);
    self->iteration.push_back(iteration);
    self->change.push_back(change);
  }
};

// Each setting has one source: Hidden Data EM refuses one that another field already gives
// (the run's deadline, the prior m_step.l2, the model's stationary form) instead of overwriting it.
TEST(HiddenDataEm, RefusesASettingGivenTwice) {
  auto p = testing::MakeRandomProblem(41);
  const MdpView mdp = p.mdp();
  auto demos = testing::SampleExpert(p, 4, 6, 61);
  std::vector<std::uint8_t> hidden(6, 0);
  hidden[1] = 1;
  ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
  ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, 6, demos->total_steps(), 3));
  HiddenDataEmWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 6, demos->total_steps(), 3), Status::kOk);
  std::vector<double> theta(static_cast<std::size_t>(mdp.num_features()));
  const Clock clock{[](const void*) -> std::uint64_t { return 0; }, nullptr};  // time stands still
  const auto solve = [&](const HiddenDataEmOptions& options) {
    return SolveHiddenDataEm(mdp, *demos, options, w, theta, nullptr);
  };
  HiddenDataEmOptions base;
  base.max_iterations = 2;
  base.m_step_method = MStepMethod::kStochastic;
  base.stochastic.iterations = 20;
  ASSERT_EQ(solve(base), Status::kOk);
  HiddenDataEmOptions l2 = base;
  l2.stochastic.l2 = 0.1;  // the prior is m_step.l2
  EXPECT_EQ(solve(l2), Status::kInvalidOptions);
  HiddenDataEmOptions form = base;
  form.m_step.policy = MaxEntPolicy::kStationary;  // the SGD policy must then be stationary too
  EXPECT_EQ(solve(form), Status::kInvalidOptions);
  form.stochastic.policy = SgdPolicy::kStationary;
  EXPECT_EQ(solve(form), Status::kOk);
  for (int which = 0; which < 4; ++which) {
    SCOPED_TRACE(::testing::Message() << "deadline " << which);
    HiddenDataEmOptions twice = base;
    const Deadline later = Deadline::AfterSeconds(clock, 100.0);
    if (which == 0) twice.gibbs.deadline = later;
    if (which == 1) twice.stochastic.deadline = later;
    if (which == 2) twice.m_step.optimizer.deadline = later;
    if (which == 3) twice.m_step.lbfgs.deadline = later;
    EXPECT_EQ(solve(twice), Status::kInvalidOptions);
  }
  HiddenDataEmOptions run = base;
  run.deadline = Deadline::AfterSeconds(clock, 100.0);  // the run's own is where a deadline goes
  EXPECT_EQ(solve(run), Status::kOk);
}

TEST(HiddenDataEm, SummarySaysHowTheKeptRestartEnded) {
  auto p = testing::MakeRandomProblem(41);
  const MdpView mdp = p.mdp();
  auto demos = testing::SampleExpert(p, 10, 10, 61);
  std::vector<std::uint8_t> hidden(6, 0);
  hidden[1] = hidden[4] = 1;
  ASSERT_EQ(OccludeStates(hidden, *demos), Status::kOk);
  int kept_the_unsettled = 0;
  for (const int settling : {0, 1}) {
    SCOPED_TRACE(::testing::Message() << "restart " << settling << " settles");
    testing::ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(mdp.sizes, 10, demos->total_steps(), 3));
    HiddenDataEmWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 10, demos->total_steps(), 3), Status::kOk);
    ScriptedMStep script;
    script.settling = settling;
    HiddenDataEmOptions options;
    options.hidden_candidates = hidden;
    options.restarts = 2;
    options.max_iterations = script.calls_per_restart;
    options.weight_tolerance = 0.1;
    options.m_step_hook = MStepHook{&ScriptedMStep::Solve, &script};
    ObservedIterations seen;
    options.observer = EmIterationObserver{&ObservedIterations::Notify, &seen};
    std::vector<double> theta(4);
    HiddenDataEmSummary summary;
    ASSERT_EQ(SolveHiddenDataEm(mdp, *demos, options, w, theta, &summary), Status::kOk);
    EXPECT_EQ(script.calls, 1 + script.calls_per_restart);
    EXPECT_EQ(summary.restarts_run, 2);
    EXPECT_EQ(summary.restarts_converged, 1);
    EXPECT_EQ(summary.iterations, 1 + script.calls_per_restart);
    ASSERT_TRUE(summary.best_restart == 0 || summary.best_restart == 1);
    EXPECT_EQ(summary.termination,
              summary.best_restart == settling ? Termination::kConverged : Termination::kIterationLimit);
    kept_the_unsettled += summary.best_restart != settling ? 1 : 0;
    // The observer hears every iteration: the settling restart's one (no change) and the other's
    // three, whose weights move by 0.5 from the second on.
    const std::vector<int> restarts = settling == 0 ? std::vector<int>{0, 1, 1, 1} : std::vector<int>{0, 0, 0, 1};
    const std::vector<int> iterations = settling == 0 ? std::vector<int>{1, 1, 2, 3} : std::vector<int>{1, 2, 3, 1};
    EXPECT_EQ(seen.restart, restarts);
    EXPECT_EQ(seen.iteration, iterations);
    ASSERT_EQ(seen.change.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
      const bool settles = seen.restart[i] == settling;
      if (settles) {
        EXPECT_EQ(seen.change[i], 0.0) << i;
      } else if (seen.iteration[i] > 1) {
        EXPECT_EQ(seen.change[i], 0.5) << i;
      }
    }
    std::printf("restart %d settles: kept restart %d\n", settling, summary.best_restart);
  }
  // The case the summary used to get wrong (it said kConverged whenever any restart had
  // converged) happens here at least once.
  EXPECT_GE(kept_the_unsettled, 1);
}

TEST(EStep, PerTrajectoryCandidatesEqualSeparateRunsWithTheirOwnMasks) {
  auto p = testing::MakeRandomProblem(14);
  const MdpView mdp = p.mdp();
  auto demos = testing::SampleExpert(p, 2, 6, 21);
  // Trajectory 0 cannot be seen in states 1 and 2, trajectory 1 in states 4 and 5.
  std::vector<std::uint8_t> masks(12, 0);
  masks[1] = masks[2] = 1;
  masks[6 + 4] = masks[6 + 5] = 1;
  for (std::int32_t i = 0; i < 2; ++i) {
    for (Step& x : demos->MutableTrajectory(i)) {
      if (x.state >= 0 && masks[static_cast<std::size_t>(i * 6 + x.state)] != 0) x = Step{};
    }
  }
  std::vector<double> pi(24, 0.25);
  testing::ArenaBuffer buffer(EStepWorkspace::Bytes(mdp.sizes, 6) + 3 * DemonstrationStatistics::Bytes(mdp.sizes, 6));
  EStepWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.sizes, 6), Status::kOk);
  DemonstrationStatistics joint, single[2];
  ASSERT_EQ(joint.Create(buffer.arena, mdp.sizes, 6), Status::kOk);
  for (auto& s : single) ASSERT_EQ(s.Create(buffer.arena, mdp.sizes, 6), Status::kOk);
  EStepModel model;
  model.policy = pi;
  model.hidden_candidates = masks;
  EStepOutput out;
  out.stats = &joint;
  ASSERT_EQ(ExpectationByForwardBackward(mdp, *demos, model, w, out), Status::kOk);
  double separate_likelihood = 0.0;
  for (std::int32_t i = 0; i < 2; ++i) {
    FixedTrajectories<1, 6> one;
    ASSERT_EQ(one.Begin(), Status::kOk);
    for (const Step& x : demos->Trajectory(i)) ASSERT_EQ(one.Append(x), Status::kOk);
    EStepModel own = model;
    own.hidden_candidates = std::span<const std::uint8_t>(masks).subspan(static_cast<std::size_t>(i) * 6, 6);
    EStepOutput o;
    o.stats = &single[i];
    ASSERT_EQ(ExpectationByForwardBackward(mdp, one, own, w, o), Status::kOk);
    separate_likelihood += o.log_likelihood;
  }
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(joint.feature_counts[k], 0.5 * (single[0].feature_counts[k] + single[1].feature_counts[k]), 1e-12);
  }
  EXPECT_NEAR(out.log_likelihood, separate_likelihood, 1e-10);
  // The same with the enumeration.
  DemonstrationStatistics enumerated;
  testing::ArenaBuffer more(DemonstrationStatistics::Bytes(mdp.sizes, 6));
  ASSERT_EQ(enumerated.Create(more.arena, mdp.sizes, 6), Status::kOk);
  EStepOutput e;
  e.stats = &enumerated;
  ASSERT_EQ(ExpectationByEnumeration(mdp, *demos, model, 100000000, w, e), Status::kOk);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(enumerated.feature_counts[k], joint.feature_counts[k], 1e-12);
}

}  // namespace
}  // namespace irl
