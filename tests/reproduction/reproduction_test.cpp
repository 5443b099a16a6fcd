// Small seeded versions of the experiments R1-R12 and R16-R18 (docs/gallery/README.md), each asserting its claim on
// numbers, and of the l2 sweep that the learners' default L2 weight and restarts are chosen from.
// Trial seeds 1, 2, ... are the sweeps' trials 0, 1, ... (irl_experiment --seed 1, the default), so
// every number here is also a row of the full sweep's CSV.
//
// Where the dissertation's claim does not hold in this code base, the test asserts what does
// hold and says so in a comment marked DISCREPANCY.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "sweeps.hpp"
#include "trials.hpp"

namespace irl::experiments {
namespace {

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v;
  return values.empty() ? std::nan("") : sum / static_cast<double>(values.size());
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// ILE and LBA of one experiment point over trial seeds 1..trials.
struct Point {
  std::vector<double> ile;
  std::vector<double> lba;
  std::vector<LearningOutcome> outcomes;
  [[nodiscard]] double mean_ile() const { return Mean(ile); }
  [[nodiscard]] double mean_lba() const { return Mean(lba); }
};

template <class Run>
Point Collect(int trials, Run&& run) {
  Point p;
  for (int t = 0; t < trials; ++t) {
    const auto seed = static_cast<std::uint64_t>(1 + t);
    LearningOutcome o = run(seed);
    EXPECT_EQ(o.status, Status::kOk) << "seed " << seed << ": " << StatusMessage(o.status);
    if (o.status == Status::kOk) {
      p.ile.push_back(o.metrics.ile);
      p.lba.push_back(o.metrics.lba);
    }
    p.outcomes.push_back(std::move(o));
  }
  return p;
}

Point RandomMdpPoint(int trajectories, int occluded_states, int trials) {
  return Collect(trials, [&](std::uint64_t seed) {
    RandomMdpTrial setup;
    setup.trajectories = trajectories;
    setup.occluded_states = occluded_states;
    return RunRandomMdpTrial(setup, seed);
  });
}

Point FugitivePoint(Learner learner, FugitiveOcclusion occlusion, int trajectories, int trials,
                    double l2 = MaxEntOptions{}.l2, bool em_shortcut = true) {
  return Collect(trials, [&](std::uint64_t seed) {
    FugitiveTrial setup;
    setup.learner = learner;
    setup.occlusion = occlusion;
    setup.trajectories = trajectories;
    setup.l2 = l2;
    setup.em_shortcut = em_shortcut;
    return RunFugitiveTrial(setup, seed);
  });
}

/// Trials in which two learners' ILE agree to 1e-9 (same seeds, so the same demonstrations).
int IdenticalTrials(const Point& a, const Point& b) {
  int same = 0;
  for (std::size_t i = 0; i < a.outcomes.size() && i < b.outcomes.size(); ++i) {
    same += std::fabs(a.outcomes[i].metrics.ile - b.outcomes[i].metrics.ile) < 1e-9 ? 1 : 0;
  }
  return same;
}

// ---------------------------------------------------------------------------------------------
// R1 (Fig. 2.6) and R2 (Fig. 4.1): IRL* on random 6 x 4 MDPs, trajectories of length 10
// ---------------------------------------------------------------------------------------------

constexpr int kRandomMdpTrials = 30;

TEST(R1RandomMdps, IrlStarErrorFallsAndAccuracyRisesAsTrajectoriesAreAdded) {
  const Point one = RandomMdpPoint(1, 0, kRandomMdpTrials);
  const Point ten = RandomMdpPoint(10, 0, kRandomMdpTrials);
  const Point fifty = RandomMdpPoint(50, 0, kRandomMdpTrials);
  std::printf("R1: mean ILE %.4f / %.4f / %.4f and LBA %.3f / %.3f / %.3f with 1 / 10 / 50 trajectories\n",
              one.mean_ile(), ten.mean_ile(), fifty.mean_ile(), one.mean_lba(), ten.mean_lba(), fifty.mean_lba());
  // Measured: ILE 0.670 / 0.080 / 0.039, LBA 0.856 / 0.961 / 0.989.
  EXPECT_LT(ten.mean_ile(), 0.5 * one.mean_ile());
  EXPECT_LT(fifty.mean_ile(), ten.mean_ile());
  EXPECT_GT(ten.mean_lba(), one.mean_lba() + 0.05);
  EXPECT_GT(fifty.mean_lba(), ten.mean_lba());
}

TEST(R2RandomMdpsUnderOcclusion, IrlStarErrorRisesAndAccuracyFallsWithOccludedStates) {
  const Point none = RandomMdpPoint(10, 0, kRandomMdpTrials);
  const Point three = RandomMdpPoint(10, 3, kRandomMdpTrials);
  const Point all = RandomMdpPoint(10, 6, kRandomMdpTrials);
  std::printf("R2: mean ILE %.3f / %.3f / %.3f and LBA %.3f / %.3f / %.3f with 0 / 3 / 6 states occluded\n",
              none.mean_ile(), three.mean_ile(), all.mean_ile(), none.mean_lba(), three.mean_lba(), all.mean_lba());
  // Measured: ILE 0.080 / 3.62 / 42.0, LBA 0.961 / 0.833 / 0.250.
  EXPECT_GT(three.mean_ile(), none.mean_ile() + 1.0);
  EXPECT_GT(all.mean_ile(), three.mean_ile() + 10.0);
  EXPECT_LT(three.mean_lba(), none.mean_lba() - 0.05);
  EXPECT_LT(all.mean_lba(), three.mean_lba() - 0.2);
}

TEST(R2RandomMdpsUnderOcclusion, WithNothingOccludedItIsR1AtTenTrajectories) {
  // Through the sweeps themselves: R2's point "0 occluded states" and R1's point "10
  // trajectories" run the same trial on the same seed, so their rows agree in every field but
  // the time taken.
  Flags flags;
  Sweep r1, r2;
  std::string error;
  ASSERT_TRUE(MakeSweep("r1", flags, &r1, &error)) << error;
  ASSERT_TRUE(MakeSweep("r2", flags, &r2, &error)) << error;
  const std::size_t seconds = static_cast<std::size_t>(
      std::find(r1.result_columns.begin(), r1.result_columns.end(), "seconds") - r1.result_columns.begin());
  ASSERT_LT(seconds, r1.result_columns.size());
  ASSERT_EQ(r1.result_columns, r2.result_columns);
  for (int t = 0; t < kRandomMdpTrials; ++t) {
    const auto seed = static_cast<std::uint64_t>(1 + t);
    std::vector<std::string> a = r1.run(TrialKey{{"10"}, t, seed});
    std::vector<std::string> b = r2.run(TrialKey{{"0"}, t, seed});
    ASSERT_EQ(a.size(), b.size());
    a[seconds].clear();
    b[seconds].clear();
    EXPECT_EQ(a, b) << "seed " << seed;
    EXPECT_EQ(a[0], "ok");
  }
}

// ---------------------------------------------------------------------------------------------
// R3, R4, R5 (Fig. 4.4): the fugitive grid, trajectories of 5 steps
// ---------------------------------------------------------------------------------------------

constexpr int kFugitiveTrials = 30;

TEST(R3FugitiveWithoutOcclusion, HiddenDataEmCoincidesWithMaxEnt) {
  for (const int n : {5, 50}) {
    SCOPED_TRACE(::testing::Message() << n << " trajectories");
    const Point maxent = FugitivePoint(Learner::kMaxEntDrop, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    const Point hdem = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    const int same = IdenticalTrials(maxent, hdem);
    std::printf("R3, %d trajectories: mean ILE MaxEnt %.3f, Hidden Data EM %.3f; identical in %d of %d trials\n", n,
                maxent.mean_ile(), hdem.mean_ile(), same, kFugitiveTrials);
    // With nothing hidden the E-step is the identity and Hidden Data EM solves MaxEnt IRL's own
    // program with the same optimiser from the same start: the curves coincide exactly.
    EXPECT_EQ(same, kFugitiveTrials);
    EXPECT_EQ(hdem.mean_ile(), maxent.mean_ile());
  }
}

// The same claim through EM's own iterations: random starting weights, an E-step that returns the
// empirical counts, M-steps warm-started from the last weights. The prior makes the program
// strictly convex, so EM must reach MaxEnt's one solution, and the learned behaviour is the same.
TEST(R3FugitiveWithoutOcclusion, HiddenDataEmsIterationsReachMaxEntsSolution) {
  for (const int n : {5, 50}) {
    SCOPED_TRACE(::testing::Message() << n << " trajectories");
    const Point maxent = FugitivePoint(Learner::kMaxEntDrop, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    const Point hdem =
        FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kNone, n, kFugitiveTrials, MaxEntOptions{}.l2, false);
    double largest = 0.0;  // the largest weight difference over the trials
    int iterated = 0;
    for (std::size_t i = 0; i < maxent.outcomes.size(); ++i) {
      for (std::size_t f = 0; f < maxent.outcomes[i].weights.size(); ++f) {
        largest = std::max(largest, std::fabs(maxent.outcomes[i].weights[f] - hdem.outcomes[i].weights[f]));
      }
      iterated += hdem.outcomes[i].iterations > 1 ? 1 : 0;
    }
    std::printf("R3 through EM's iterations, %d trajectories: mean ILE MaxEnt %.4f, Hidden Data EM %.4f; identical "
                "in %d of %d trials; largest weight difference %.2e\n",
                n, maxent.mean_ile(), hdem.mean_ile(), IdenticalTrials(maxent, hdem), kFugitiveTrials, largest);
    EXPECT_EQ(iterated, kFugitiveTrials);  // the iterations ran
    EXPECT_EQ(IdenticalTrials(maxent, hdem), kFugitiveTrials);
    EXPECT_LT(largest, 1e-3);
  }
}

// The dissertation's claim is of its program, without a prior on the weights: the fugitive's
// optimal (deterministic) policy gives counts that the unregularised MaxEnt dual only reaches as
// the weights grow, and IRL*, which takes the optimal policy of its weights, does better.
TEST(R3FugitiveWithoutOcclusion, IrlStarHasTheLowestErrorWithShortTrajectories) {
  for (const int n : {5, 20, 50}) {
    SCOPED_TRACE(::testing::Message() << n << " trajectories");
    const Point maxent = FugitivePoint(Learner::kMaxEntDrop, FugitiveOcclusion::kNone, n, kFugitiveTrials, 0.0);
    const Point irl_star = FugitivePoint(Learner::kIrlStar, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    const Point hdem = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kNone, n, kFugitiveTrials, 0.0);
    std::printf("R3 without the prior, %d trajectories: mean ILE IRL* %.4f, MaxEnt %.3f, Hidden Data EM %.3f\n", n,
                irl_star.mean_ile(), maxent.mean_ile(), hdem.mean_ile());
    EXPECT_LT(irl_star.mean_ile(), 0.5 * maxent.mean_ile());
    EXPECT_LT(irl_star.mean_ile(), 0.5 * hdem.mean_ile());
  }
}

// With the default prior the MaxEnt program has a finite minimiser, and it learns the fugitive
// better than IRL* does: the dissertation's claim does not hold for the library's defaults.
TEST(R3FugitiveWithoutOcclusion, WithTheDefaultPriorMaxEntIsAsGoodAsIrlStar) {
  for (const int n : {5, 20, 50}) {
    SCOPED_TRACE(::testing::Message() << n << " trajectories");
    const Point maxent = FugitivePoint(Learner::kMaxEntDrop, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    const Point irl_star = FugitivePoint(Learner::kIrlStar, FugitiveOcclusion::kNone, n, kFugitiveTrials);
    std::printf("R3 with the default prior, %d trajectories: mean ILE IRL* %.4f, MaxEnt %.4f\n", n,
                irl_star.mean_ile(), maxent.mean_ile());
    EXPECT_LE(maxent.mean_ile(), irl_star.mean_ile());
  }
}

TEST(R4FugitiveLastColumnOccluded, MaxEntFailsBadlyAndHiddenDataEmDoesNot) {
  const int n = 20;
  const Point maxent = FugitivePoint(Learner::kMaxEntDrop, FugitiveOcclusion::kLastColumn, n, kFugitiveTrials);
  const Point irl_star = FugitivePoint(Learner::kIrlStar, FugitiveOcclusion::kLastColumn, n, kFugitiveTrials);
  const Point hdem = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kLastColumn, n, kFugitiveTrials);
  std::printf("R4, %d trajectories: mean ILE MaxEnt %.2f, IRL* %.2f, Hidden Data EM %.3f; median IRL* %.3f, "
              "Hidden Data EM %.3f\n",
              n, maxent.mean_ile(), irl_star.mean_ile(), hdem.mean_ile(), Median(irl_star.ile), Median(hdem.ile));
  // Measured: MaxEnt 67.35 in every trial (it never sees a goal or penalty feature and learns to
  // avoid the last column), Hidden Data EM 0.69.
  EXPECT_GT(maxent.mean_ile(), 10.0 * hdem.mean_ile());
  EXPECT_GT(Median(maxent.ile), 50.0);
  // DISCREPANCY: the dissertation has Hidden Data EM "perform as well as IRL*". Here they agree
  // in the typical trial (both medians are 0) but not on average: IRL* fails badly in some
  // trials (its Nelder-Mead stops on a plateau of the Q - V objective), so its mean ILE is 11.7
  // against Hidden Data EM's 0.69. Hidden Data EM is at least as good as IRL*.
  EXPECT_LT(Median(hdem.ile), 0.1);
  EXPECT_LT(Median(irl_star.ile), 0.1);
  EXPECT_LE(hdem.mean_ile(), irl_star.mean_ile());
}

TEST(R5FugitiveUnderAMovingUav, HiddenDataEmErrorFallsAsTrajectoriesAreAdded) {
  const Point two = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kUav, 2, kFugitiveTrials);
  const Point five = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kUav, 5, kFugitiveTrials);
  const Point fifty = FugitivePoint(Learner::kHiddenDataEm, FugitiveOcclusion::kUav, 50, kFugitiveTrials);
  std::printf("R5: mean ILE %.2f / %.2f / %.2f with 2 / 5 / 50 trajectories\n", two.mean_ile(), five.mean_ile(),
              fifty.mean_ile());
  // Measured: 37.3 / 9.3 / 0.95. Each trajectory's own occlusion mask is given to Hidden Data EM
  // (the states where the fugitive can be when it is not seen).
  EXPECT_LT(five.mean_ile(), two.mean_ile());
  EXPECT_LT(fifty.mean_ile(), 0.1 * two.mean_ile());
}

// ---------------------------------------------------------------------------------------------
// R6 (Fig. 4.6): time of the exact E-step by enumeration against the Gibbs E-step
// ---------------------------------------------------------------------------------------------

struct EStepPoint {
  std::vector<EStepTimingOutcome> outcomes;  ///< one per seed, capped ones included
};

EStepPoint EStepRuns(const char* method, int length, int trajectories, int trials) {
  EStepPoint p;
  for (int t = 0; t < trials; ++t) {
    EStepTimingTrial setup;
    setup.method = RegistryLearner(method);
    setup.length = length;
    setup.trajectories = trajectories;
    setup.em_iterations = 1;
    setup.max_completions = 48 * 48 * 48;  // up to three hidden steps per trajectory, to stay quick
    p.outcomes.push_back(RunEStepTimingTrial(setup, static_cast<std::uint64_t>(1 + t)));
  }
  return p;
}

TEST(R6ExactAgainstSampledEStep, EnumerationWorkGrowsFarFasterThanGibbsDraws) {
  constexpr int kTrials = 8;
  const EStepPoint enum_small = EStepRuns("hdem-enumerate", 5, 2, kTrials);
  const EStepPoint enum_large = EStepRuns("hdem-enumerate", 6, 10, kTrials);
  const EStepPoint gibbs_small = EStepRuns("hdem-gibbs", 5, 2, kTrials);
  const EStepPoint gibbs_large = EStepRuns("hdem-gibbs", 6, 10, kTrials);
  // Work, which is exactly reproducible: completions enumerated per E-step (48^h summed over
  // trajectories) against the Gibbs chain's draws, averaged over the same seeds.
  std::vector<double> completions_small, completions_large, draws_small, draws_large;
  // Time of one E-step, over the seeds where enumeration was not capped at either point.
  std::vector<double> enum_time_small, enum_time_large, gibbs_time_small, gibbs_time_large;
  int capped = 0;
  for (int t = 0; t < kTrials; ++t) {
    const auto i = static_cast<std::size_t>(t);
    completions_small.push_back(gibbs_small.outcomes[i].completions);
    completions_large.push_back(gibbs_large.outcomes[i].completions);
    draws_small.push_back(static_cast<double>(gibbs_small.outcomes[i].gibbs_draws));
    draws_large.push_back(static_cast<double>(gibbs_large.outcomes[i].gibbs_draws));
    EXPECT_EQ(gibbs_small.outcomes[i].status, Status::kOk);
    EXPECT_EQ(gibbs_large.outcomes[i].status, Status::kOk);
    if (enum_small.outcomes[i].cap != "none" || enum_large.outcomes[i].cap != "none") {
      ++capped;
      continue;
    }
    enum_time_small.push_back(enum_small.outcomes[i].e_step_seconds);
    enum_time_large.push_back(enum_large.outcomes[i].e_step_seconds);
    gibbs_time_small.push_back(gibbs_small.outcomes[i].e_step_seconds);
    gibbs_time_large.push_back(gibbs_large.outcomes[i].e_step_seconds);
  }
  const double completion_growth = Mean(completions_large) / Mean(completions_small);
  const double draw_growth = Mean(draws_large) / Mean(draws_small);
  const double enum_growth = Mean(enum_time_large) / Mean(enum_time_small);
  const double gibbs_growth = Mean(gibbs_time_large) / Mean(gibbs_time_small);
  std::printf("R6: from 2 trajectories of 5 steps to 10 of 6, completions grow %.0fx and Gibbs draws %.1fx; "
              "E-step time grows %.1fx (enumeration) and %.1fx (Gibbs) over %zu uncapped seeds (%d capped); "
              "at 10 x 6 one E-step takes %.2e s (enumeration) and %.2e s (Gibbs)\n",
              completion_growth, draw_growth, enum_growth, gibbs_growth, enum_time_large.size(), capped,
              Mean(enum_time_large), Mean(gibbs_time_large));
  // Measured: completions 313x, draws 4.0x; time 17.6x against 3.5x; 5.3e-3 s against 3.4e-4 s.
  // Only the work is asserted: the times are wall-clock and depend on what else the machine
  // runs (a loaded machine once gave a ratio below 2), so they are printed for the reader, and
  // measured on an idle machine by `irl_experiment r6` (docs/gallery/r6.png).
  EXPECT_GT(completion_growth, 20.0 * draw_growth);
  ASSERT_GE(enum_time_large.size(), 2u);
}

// ---------------------------------------------------------------------------------------------
// R7 (Table 4.1): ball sorting, learned weights run on the robot
// ---------------------------------------------------------------------------------------------

TEST(R7BallSorting, HiddenDataEmDamagesNoBallAndMatchesTheOcclusionFreeControl) {
  constexpr int kTrials = 2;
  double irl_star_sorted = 0.0, irl_star_damaged = 0.0, maxent_damaged = 0.0, hdem_sorted = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    const auto seed = static_cast<std::uint64_t>(1 + t);
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    BallSortingOutcome outcome[4];
    const Learner learners[4] = {Learner::kMaxEntDrop, Learner::kIrlStar, Learner::kHiddenDataEm,
                                 Learner::kMaxEntComplete};
    for (int m = 0; m < 4; ++m) {
      BallSortingTrial setup;
      setup.learner = learners[m];
      outcome[m] = RunBallSortingTrial(setup, seed);
      ASSERT_EQ(outcome[m].status, Status::kOk) << LearnerName(learners[m]);
      std::printf("R7, seed %d, %-15s: sorted %.2f, wrong bin %.2f, dropped %.2f, damaged %.0f (expected counts)\n",
                  static_cast<int>(seed), LearnerName(learners[m]), outcome[m].expected.sorted,
                  outcome[m].expected.wrong_bin, outcome[m].expected.dropped, outcome[m].expected.damaged);
    }
    const BallSortingOutcome& maxent = outcome[0];
    const BallSortingOutcome& irl_star = outcome[1];
    const BallSortingOutcome& hdem = outcome[2];
    const BallSortingOutcome& control = outcome[3];
    // Hidden Data EM and the control sort every ball into its bin, grip exactly the soft balls
    // softly (so damage none), and choose the same robot policy.
    EXPECT_EQ(hdem.expected.wrong_bin, 0.0);
    EXPECT_EQ(hdem.expected.damaged, 0.0);
    EXPECT_EQ(control.expected.wrong_bin, 0.0);
    EXPECT_EQ(control.expected.damaged, 0.0);
    EXPECT_EQ(hdem.robot_actions, control.robot_actions);
    // IRL* (started from random weights, see trials.hpp) sorts into the right bins: the Q - V
    // term of the observed moves to the bins fixes them. Its grips are not learned.
    EXPECT_EQ(irl_star.expected.wrong_bin, 0.0);
    EXPECT_GE(irl_star.expected.damaged, hdem.expected.damaged);
    irl_star_sorted += irl_star.expected.sorted / kTrials;
    irl_star_damaged += irl_star.expected.damaged / kTrials;
    hdem_sorted += hdem.expected.sorted / kTrials;
    // MaxEnt IRL with the hidden grabs and releases dropped sees every move to a bin but never
    // a soft grip: it sorts every ball into its bin and keeps the firm grip, damaging every
    // soft ball (Table 4.1: 11 of 12).
    EXPECT_EQ(maxent.expected.wrong_bin, 0.0);
    EXPECT_EQ(maxent.expected.damaged, 12.0);
    maxent_damaged += maxent.expected.damaged / kTrials;
  }
  // Measured (seeds 1 and 2): IRL* damages 6 and 0 soft balls, between Hidden Data EM's 0 and
  // MaxEnt's 12.
  EXPECT_GT(irl_star_damaged, 0.0);
  EXPECT_LT(irl_star_damaged, maxent_damaged);
  EXPECT_GT(irl_star_sorted, 0.0);
  EXPECT_GT(hdem_sorted, 0.0);
}

// ---------------------------------------------------------------------------------------------
// R8 (Fig. 7.13) and R9 (Fig. 7.14): the stochastic-gradient M-steps of Hidden Data EM
// ---------------------------------------------------------------------------------------------

const host::MStepEntry* const kStochasticMSteps[3] = {RegistryMStep("sgd"), RegistryMStep("sgd-approx"),
                                                     RegistryMStep("sgd-empirical")};

struct MStepPoint {
  std::vector<MStepOutcome> outcomes;  ///< one per seed
  [[nodiscard]] double mean_ile() const {
    std::vector<double> v;
    for (const MStepOutcome& o : outcomes) v.push_back(o.metrics.ile);
    return Mean(v);
  }
};

MStepPoint MStepRuns(const MStepTrial& setup, int trials) {
  MStepPoint p;
  for (int t = 0; t < trials; ++t) {
    const auto seed = static_cast<std::uint64_t>(1 + t);
    p.outcomes.push_back(RunMStepTrial(setup, seed));
    EXPECT_EQ(p.outcomes.back().status, Status::kOk)
        << MStepMethodName(setup.method) << ", seed " << seed << ": " << StatusMessage(p.outcomes.back().status);
  }
  return p;
}

TEST(R8MStepError, SgdEmpiricalHasTheLowestErrorAndSgdAndSgdApproxAreClose) {
  // The sweep's setup (6 x 4 random MDPs with one indicator feature per state-action pair, 10
  // trajectories of length 10, Gibbs E-step) at 0 and 1 occluded states, where a trial is
  // cheapest. ILE is heavy-tailed here (a few trials fail by 20 to 40 while most reach 0), so
  // besides the means the methods are compared trial by trial on the same seeds.
  constexpr int kTrials = 8;
  for (const int occluded : {0, 1}) {
    SCOPED_TRACE(::testing::Message() << occluded << " occluded states");
    MStepPoint p[3];
    for (int m = 0; m < 3; ++m) {
      MStepTrial setup;
      setup.method = kStochasticMSteps[m];
      setup.occluded_states = occluded;
      // The dissertation's program. With the default prior the three come out close (here mean ILE
      // 0.317 / 0.317 / 0.341 at 0 occluded states, 0.317 / 0.317 / 0.353 at 1), and SGD-Empirical
      // is no longer the lowest.
      setup.l2 = 0.0;
      p[m] = MStepRuns(setup, kTrials);
    }
    int empirical_lowest = 0;  // trials where SGD-Empirical's ILE is at most both others'
    double sgd_gap = 0.0;      // mean |ILE(SGD) - ILE(SGD-Approx)| over the trials
    for (int t = 0; t < kTrials; ++t) {
      const auto i = static_cast<std::size_t>(t);
      const double e = p[2].outcomes[i].metrics.ile;
      const bool lowest = e <= p[0].outcomes[i].metrics.ile + 1e-9 && e <= p[1].outcomes[i].metrics.ile + 1e-9;
      empirical_lowest += lowest ? 1 : 0;
      sgd_gap += std::fabs(p[0].outcomes[i].metrics.ile - p[1].outcomes[i].metrics.ile) / kTrials;
    }
    std::printf("R8, %d occluded: mean ILE SGD %.3f, SGD-Approx %.3f, SGD-Empirical %.3f; SGD-Empirical lowest "
                "(ties included) in %d of %d trials; mean |SGD - SGD-Approx| %.3f\n",
                occluded, p[0].mean_ile(), p[1].mean_ile(), p[2].mean_ile(), empirical_lowest, kTrials, sgd_gap);
    // Measured: 0 occluded, mean ILE 0.197 / 0.276 / 0.188, SGD-Empirical lowest in 7 of 8,
    // gap 0.079; 1 occluded, 0.706 / 4.924 / 0.174, lowest in 8 of 8 (the sweep's 30 trials:
    // SGD-Empirical at most both others in 26 and 26 of 30 at 0 and 1 occluded states).
    EXPECT_LT(p[2].mean_ile(), p[0].mean_ile());
    EXPECT_LT(p[2].mean_ile(), p[1].mean_ile());
    EXPECT_GE(empirical_lowest, kTrials * 3 / 4);
    // SGD and SGD-Approx are close. At 1 occluded state one seed (seed 2: SGD-Approx 37.25,
    // SGD 4.07) separates their means in this small sample; over the sweep's 30 trials they
    // are 3.19 and 3.01 there, so closeness is asserted where it shows in 8 trials.
    if (occluded == 0) {
      EXPECT_LT(sgd_gap, 0.25);
      EXPECT_NEAR(p[0].mean_ile(), p[1].mean_ile(), 0.25);
    }
  }
  // The sweep with 300 trials per point (irl_experiment r8 --trials 300): SGD-Empirical has the
  // lowest mean ILE at 0 to 5 occluded states, 3.7 to 4.9 paired standard errors below both
  // others at 0 to 4; at 5 and 6 the three are within 2 standard errors of each other (6:
  // SGD-Approx 37.1, SGD-Empirical 37.7, SGD 38.5). SGD and SGD-Approx are close at every level:
  // the median paired difference is 0 and the mean within 1.9 standard errors. Those points are
  // too costly to assert here.
}

TEST(R9MStepTime, SgdRecomputesItsStateDistributionAndItsApproximationsDoNot) {
  // The sweep's setup (25 x 4 random MDPs, 10 trajectories, nothing occluded; SGD's mu_t
  // recomputed from mu_0 at every update, as the dissertation computes it) with one EM
  // iteration and M-steps of 2,000 updates instead of 10,000. Time itself is the sweep's and the
  // benchmark's to measure (BM_StochasticMStep in learning_benchmark); what is asserted here is
  // the work that makes the difference, counted by the M-step itself.
  //
  // Push-forwards of the state distribution (O(S A K) each). Update k works on step
  // t = k mod L; SGD pushes t times, SGD-Approx once (t > 0), SGD-Empirical never. Over 2,000
  // updates, whatever the policy:
  //   SGD        (2000 / L) * L (L - 1) / 2 = 1000 (L - 1): 24,000 at L = 25, 99,000 at L = 100;
  //   SGD-Approx (2000 / L) * (L - 1):                       1,920 at L = 25,  1,980 at L = 100.
  // So SGD's visitation cost per update grows linearly with the length and its approximations'
  // stays flat: Fig. 7.14's "SGD-Approx and SGD-Empirical take constant time regardless of the
  // length".
  //
  // Policy sweeps (soft Bellman backups over all states, O(S A K) and S A exponentials each),
  // which all three methods make alike. The policy is recomputed before update 0, every r
  // updates and once at the end: floor(1999 / r) + 2 times.
  // - Time-indexed, L sweeps each time. Refreshed every r = 10 updates, as the dissertation
  //   does, that is 201 L sweeps (5,025 at L = 25, 20,100 at L = 100): no method would be
  //   constant in the length, and SGD's lead in cost only a constant factor (1.8x at L = 150 in
  //   the sweep). The default refreshes it every r = max(10, L) updates instead: 81 x 25 = 2,025
  //   and 21 x 100 = 2,100 sweeps, about one per update whatever the length.
  // - Stationary (the dissertation's Pr(a | s)), refreshed every 10 updates: soft value
  //   iteration's sweeps to its tolerance from a warm start, which do not depend on L.
  // Either way the approximations' whole M-step is then constant in the length, as Fig. 7.14
  // says, and SGD's grows with it.
  constexpr int kShort = 25;
  constexpr int kLong = 100;
  const std::int64_t expected[3][2] = {{24000, 99000}, {1920, 1980}, {0, 0}};
  for (const SgdPolicy policy : {SgdPolicy::kTimeIndexed, SgdPolicy::kStationary}) {
    for (int m = 0; m < 3; ++m) {
      std::int64_t sweeps[2] = {0, 0};
      for (int l = 0; l < 2; ++l) {
        MStepTrial setup;
        setup.method = kStochasticMSteps[m];
        setup.states = 25;
        setup.length = l == 0 ? kShort : kLong;
        setup.em_iterations = 1;
        setup.weight_tolerance = 0.0;
        setup.sgd_iterations = 2000;
        setup.sgd_policy = policy;
        ASSERT_EQ(setup.sgd_visitation, SgdVisitation::kRecursive);
        const MStepOutcome o = RunMStepTrial(setup, 1);
        ASSERT_EQ(o.status, Status::kOk) << StatusMessage(o.status);
        EXPECT_EQ(o.m_step_visitation_steps, expected[m][l])
            << MStepMethodName(kStochasticMSteps[m]) << " at length " << setup.length;
        sweeps[l] = o.m_step_policy_sweeps;
        std::printf("R9: %-12s %-13s length %3d: %6lld push-forwards, %6lld policy sweeps, %.3f s CPU (not "
                    "asserted)\n",
                    SgdPolicyName(policy), MStepMethodName(kStochasticMSteps[m]), setup.length,
                    static_cast<long long>(o.m_step_visitation_steps), static_cast<long long>(o.m_step_policy_sweeps),
                    o.m_step_cpu_seconds);
      }
      if (policy == SgdPolicy::kTimeIndexed) {
        EXPECT_EQ(sweeps[0], 81 * kShort);
        EXPECT_EQ(sweeps[1], 21 * kLong);
      } else {
        // Measured at L = 25 / 100: SGD 19,992 / 21,228, SGD-Approx 18,266 / 17,696,
        // SGD-Empirical 16,916 / 15,561 (about 90 sweeps per refresh at discount 0.9).
        EXPECT_GT(sweeps[0], 20 * 201);  // far more than one sweep per refresh
        EXPECT_LT(static_cast<double>(sweeps[1]), 1.5 * static_cast<double>(sweeps[0]));
        EXPECT_GT(static_cast<double>(sweeps[1]), static_cast<double>(sweeps[0]) / 1.5);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// R16 (Figs. 7.17b, c), R17 (section 7.3.2): a damaged wheel and the error model
// ---------------------------------------------------------------------------------------------

TEST(R16StudentT, TailMatchesKnownValues) {
  EXPECT_NEAR(StudentTTwoTailed(0.0, 5.0), 1.0, 1e-12);
  EXPECT_NEAR(StudentTTwoTailed(1.0, 1.0), 0.5, 1e-12);            // Cauchy: Pr(|T| >= 1) = 1/2
  EXPECT_NEAR(StudentTTwoTailed(2.0, 2.0), 1.0 - 2.0 / std::sqrt(6.0), 1e-12);  // 1 - t / sqrt(2 + t^2)
  EXPECT_NEAR(StudentTTwoTailed(2.228138851986, 10.0), 0.05, 1e-9);  // the table's 97.5 % point
  EXPECT_NEAR(StudentTTwoTailed(-1.959963984540, 1e9), 0.05, 1e-7);  // normal limit
  EXPECT_NEAR(StudentTTwoTailed(12.0, 30.0) / 5.580185415199e-13, 1.0, 1e-9);  // deep tail
  const TTestResult same = WelchTTest({1.0, 2.0, 3.0}, {1.0, 2.0, 3.0});
  EXPECT_NEAR(same.p, 1.0, 1e-12);
  // Welch by hand: means 2 and 5, variances 1 and 4, n 3 and 3: t = -3 / sqrt(5/3), df = 2.94.
  const TTestResult welch = WelchTTest({1.0, 2.0, 3.0}, {3.0, 5.0, 7.0});
  EXPECT_NEAR(welch.t, -3.0 / std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(welch.degrees_of_freedom, (25.0 / 9.0) / ((1.0 / 9.0 + 16.0 / 9.0) / 2.0), 1e-12);
  // SciPy's ttest_ind(equal_var=False) gives 0.10447888668472186; the plot script's test
  // (plot_statistics_test.py) holds SciPy to the same value.
  EXPECT_NEAR(welch.p, 0.10447888668, 1e-9);
}

TEST(R16PatrolFeatureProgram, MappingsHave4And124And496DistinctSets) {
  for (std::int32_t k = 0; k < kPatrolFeaturePrograms; ++k) {
    const auto program = static_cast<PatrolFeatureProgram>(k);
    std::set<std::uint64_t> sets;
    int four = 0;
    for (std::int32_t s = 0; s < kPatrolStates; ++s) {
      for (std::int32_t a = 0; a < kPatrolActions; ++a) {
        const std::uint64_t mask = PatrolFeatureProgramMask(program, s, static_cast<PatrolAction>(a));
        EXPECT_NE(mask, 0U);
        EXPECT_EQ(mask >> PatrolFeatureProgramFeatures(program), 0U);
        four += __builtin_popcountll(mask) == 4 ? 1 : 0;
        sets.insert(mask);
      }
    }
    EXPECT_EQ(static_cast<int>(sets.size()), PatrolFeatureProgramConstraints(program));
    if (program == PatrolFeatureProgram::kPerState) {
      EXPECT_EQ(four, kPatrolStates * kPatrolActions);
    }
    if (program == PatrolFeatureProgram::kPerStateAction) {
      EXPECT_EQ(four, 495);  // and one set of 3
    }
  }
}

// 100 runs, as the sweep (seeds 1-100): a sound wheel's estimate is heavy-tailed (in about a
// fifth of the runs every observed turn of one kind succeeded, q = 1 pins its wheel to exactly
// 1), so 30 runs can show a chance difference between two sound wheels (seeds 1-30: I's left
// 0.986 against right 0.967, p = 0.0005). A run takes about 3 ms.
constexpr int kPatrolWheelTrials = 100;

struct WheelRuns {
  std::vector<double> i_left, i_right, j_left, j_right;
  int stop_chosen = 0;
  int runs = 0;
};

WheelRuns PatrolWheelRuns(bool damaged) {
  WheelRuns w;
  PatrolWheelTrial setup;
  setup.damaged = damaged;
  for (int t = 0; t < kPatrolWheelTrials; ++t) {
    const PatrolWheelOutcome o = RunPatrolWheelTrial(setup, static_cast<std::uint64_t>(1 + t));
    EXPECT_EQ(o.status, Status::kOk) << StatusMessage(o.status);
    if (o.status != Status::kOk) continue;
    w.i_left.push_back(o.i.probabilities[0]);
    w.i_right.push_back(o.i.probabilities[1]);
    w.j_left.push_back(o.j.probabilities[0]);
    w.j_right.push_back(o.j.probabilities[1]);
    w.stop_chosen += (o.i.error_model == ErrorModel::kStop ? 1 : 0) + (o.j.error_model == ErrorModel::kStop ? 1 : 0);
    w.runs += 2;
  }
  return w;
}

TEST(R16DamagedWheel, TheDamagedLeftWheelIsIdentifiedAndSoundWheelsAgree) {
  const WheelRuns damaged = PatrolWheelRuns(true);
  const TTestResult j = WelchTTest(damaged.j_left, damaged.j_right);
  std::printf("R16 damaged (%d runs): J left %.3f right %.3f, Welch t %.1f p %.3g; I left %.3f right %.3f\n",
              kPatrolWheelTrials, Mean(damaged.j_left), Mean(damaged.j_right), j.t, j.p, Mean(damaged.i_left),
              Mean(damaged.i_right));
  // True left wheel 0.7, right 0.98: learned about 0.70 and 0.96.
  EXPECT_LT(Mean(damaged.j_left), Mean(damaged.j_right) - 0.15);
  EXPECT_LT(Mean(damaged.j_left), Mean(damaged.i_left) - 0.15);
  EXPECT_LT(j.t, 0.0);
  EXPECT_LT(j.p, 1e-3);
  EXPECT_LT(PairedTTest(damaged.j_left, damaged.j_right).p, 1e-3);
  EXPECT_GT(WelchTTest(damaged.i_left, damaged.i_right).p, 0.05);

  const WheelRuns intact = PatrolWheelRuns(false);
  const TTestResult sound = WelchTTest(intact.j_left, intact.j_right);
  std::printf("R16 intact (%d runs): J left %.3f right %.3f, Welch p %.3g\n", kPatrolWheelTrials,
              Mean(intact.j_left), Mean(intact.j_right), sound.p);
  EXPECT_NEAR(Mean(intact.j_left), Mean(intact.j_right), 0.02);
  EXPECT_GT(sound.p, 0.05);

  // R17: the Stop error model is the most likely in nearly every run (both patrollers).
  std::printf("R17: Stop chosen in %d of %d patroller runs\n", damaged.stop_chosen + intact.stop_chosen,
              damaged.runs + intact.runs);
  EXPECT_GE(damaged.stop_chosen + intact.stop_chosen, (95 * (damaged.runs + intact.runs)) / 100);
}

// ---------------------------------------------------------------------------------------------
// R18 (section 7.3.5, Fig. 7.19): exact against Bernstein at 4, 124 and 496 constraints
// ---------------------------------------------------------------------------------------------

TEST(R18SolverAgreement, ProbabilitiesAgreeAndBernsteinWorkDoesNotGrowWithTheConstraints) {
  constexpr int kTrials = 15;
  double exact_time[kPatrolFeaturePrograms] = {};
  double bernstein_time[kPatrolFeaturePrograms] = {};
  double bernstein_iterations[kPatrolFeaturePrograms] = {};
  for (std::int32_t k = 0; k < kPatrolFeaturePrograms; ++k) {
    SolverAgreementTrial setup;
    setup.program = static_cast<PatrolFeatureProgram>(k);
    std::vector<double> difference, exact, bernstein, iterations;
    for (int t = 0; t < kTrials; ++t) {
      const SolverAgreementOutcome o = RunSolverAgreementTrial(setup, static_cast<std::uint64_t>(1 + t));
      ASSERT_EQ(o.status, Status::kOk) << StatusMessage(o.status);
      EXPECT_EQ(o.constraints, PatrolFeatureProgramConstraints(setup.program));
      difference.push_back(o.mean_abs_difference);
      exact.push_back(o.exact_seconds);
      bernstein.push_back(o.bernstein_seconds);
      iterations.push_back(o.bernstein_iterations);
      EXPECT_LT(o.exact_truth_error, 0.1);
      EXPECT_LT(o.bernstein_truth_error, 0.1);
    }
    exact_time[k] = Median(exact);
    bernstein_time[k] = Median(bernstein);
    bernstein_iterations[k] = Median(iterations);
    std::printf("R18 %s constraints: median mean |exact - Bernstein| %.4f, max %.4f; time exact %.2g s, Bernstein %.2g s "
                "(not asserted); median Bernstein Newton iterations %.0f\n",
                FeatureProgramName(setup.program).c_str(), Median(difference),
                *std::max_element(difference.begin(), difference.end()), exact_time[k], bernstein_time[k],
                bernstein_iterations[k]);
    // The dissertation: median 0.047, quartiles 0.026 and 0.075 (over all its trajectories).
    EXPECT_LT(Median(difference), 0.047);
    EXPECT_LT(*std::max_element(difference.begin(), difference.end()), 0.075);
  }
  // Agreement is closer than in the dissertation (median 0 at 4 constraints, where both solvers
  // meet the 4 constraints exactly, about 0.006 at 124 and 0.012 at 496). The times are printed
  // and not asserted: the time claim (Bernstein flat in the number of constraints, the exact
  // solver growing) is measured by BM_*FeatureProbabilities in bench/dynamics and by the r18
  // sweep. After its fit, the Bernstein solver works in F dimensions only, whatever the number
  // of constraints; what is asserted is that its Newton iterations do not grow with them.
  EXPECT_LE(bernstein_iterations[2], bernstein_iterations[0] + 5);
  EXPECT_LE(bernstein_iterations[1], bernstein_iterations[0] + 5);
}

// ---------------------------------------------------------------------------------------------
// l2: the L2 weight of MaxEnt and Hidden Data EM, and Hidden Data EM's restarts
// ---------------------------------------------------------------------------------------------

/// Trials 0-19 of the default-size sweep (irl_experiment l2, 50 trials).
constexpr int kL2Trials = 20;
/// The L2 weight that the sweep recommends as the default (docs/gallery/README.md, row l2).
/// Over the --full sweep's 200 trials it gives Hidden Data EM exact (1 restart) the lowest mean
/// ILE of the grid for both experts (optimal 0.532, soft 3.386).
constexpr double kRecommendedL2 = MaxEntOptions{}.l2;

/// One learner of the l2 sweep at one L2 weight over trial seeds 1..kL2Trials.
struct L2Point {
  std::vector<L2Outcome> outcomes;
  [[nodiscard]] double mean_ile() const {
    std::vector<double> v;
    for (const L2Outcome& o : outcomes) v.push_back(o.metrics.ile);
    return Mean(v);
  }
  /// Trials in which some weight reached the optimiser's bound.
  [[nodiscard]] int at_cap() const {
    int n = 0;
    for (const L2Outcome& o : outcomes) n += o.at_cap ? 1 : 0;
    return n;
  }
  [[nodiscard]] double largest_weight() const {
    double m = 0.0;
    for (const L2Outcome& o : outcomes) m = std::max(m, o.max_abs_weight);
    return m;
  }
  /// Trials in which Hidden Data EM exact from a second seed learned the same optimal policy.
  [[nodiscard]] int same_policy() const {
    int n = 0;
    for (const L2Outcome& o : outcomes) n += o.second_seed_same_policy ? 1 : 0;
    return n;
  }
};

L2Point L2Runs(ExpertKind expert, L2Method method, double l2) {
  L2Point p;
  for (int t = 0; t < kL2Trials; ++t) {
    L2Trial setup;
    setup.expert = expert;
    setup.method = method;
    setup.l2 = l2;
    const auto seed = static_cast<std::uint64_t>(1 + t);
    p.outcomes.push_back(RunL2Trial(setup, seed));
    EXPECT_EQ(p.outcomes.back().status, Status::kOk)
        << L2MethodName(method) << ", seed " << seed << ": " << StatusMessage(p.outcomes.back().status);
  }
  return p;
}

TEST(L2Sweep, WithTheOptimalExpertIrlStarIsR2AtTwoOccludedStates) {
  // The same MDP, demonstrations and hidden states as R2's trial with 2 occluded states, and
  // IRL* is deterministic: the same weights and scores.
  const L2Point star = L2Runs(ExpertKind::kOptimal, L2Method::kIrlStar, 0.0);
  const Point r2 = RandomMdpPoint(10, 2, kL2Trials);
  for (int t = 0; t < kL2Trials; ++t) {
    const auto i = static_cast<std::size_t>(t);
    EXPECT_EQ(star.outcomes[i].weights, r2.outcomes[i].weights) << "trial " << t;
    EXPECT_EQ(star.outcomes[i].metrics.ile, r2.outcomes[i].metrics.ile) << "trial " << t;
    EXPECT_EQ(star.outcomes[i].hidden_steps, r2.outcomes[i].hidden_steps) << "trial " << t;
    EXPECT_GT(star.outcomes[i].hidden_steps, 0) << "trial " << t;
  }
}

TEST(L2Sweep, WithoutTheL2TermAnOptimalExpertsWeightsReachTheCapAndWithItTheyStaySmall) {
  // A deterministic expert's counts lie on the boundary of what a soft-max policy can match, so
  // the unregularised dual has no minimum: the weights run into MinimizeAeg's bound (1e4).
  const L2Point maxent_free = L2Runs(ExpertKind::kOptimal, L2Method::kMaxEntDrop, 0.0);
  const L2Point em_free = L2Runs(ExpertKind::kOptimal, L2Method::kHdemExact, 0.0);
  const L2Point maxent = L2Runs(ExpertKind::kOptimal, L2Method::kMaxEntDrop, kRecommendedL2);
  const L2Point em = L2Runs(ExpertKind::kOptimal, L2Method::kHdemExact, kRecommendedL2);
  const L2Point soft_free = L2Runs(ExpertKind::kSoft, L2Method::kHdemExact, 0.0);
  std::printf("l2, optimal expert: trials at the cap without L2: MaxEnt %d, Hidden Data EM %d of %d; largest "
              "|weight| at L2 %g: MaxEnt %.3g, Hidden Data EM %.3g; soft expert without L2: %.3g\n",
              maxent_free.at_cap(), em_free.at_cap(), kL2Trials, kRecommendedL2, maxent.largest_weight(),
              em.largest_weight(), soft_free.largest_weight());
  // Measured: at the cap without L2 in 11 (MaxEnt) and 5 (Hidden Data EM) of 20 trials (the
  // sweep: 30 and 15 of 50, 111 and 57 of 200); at L2 0.03 the largest |weight| is 4.71 and
  // 2.88; soft expert without L2, 1.63.
  EXPECT_GE(maxent_free.at_cap(), 1);
  EXPECT_GE(em_free.at_cap(), 1);
  EXPECT_EQ(maxent.at_cap(), 0);
  EXPECT_EQ(em.at_cap(), 0);
  EXPECT_LT(maxent.largest_weight(), 10.0);
  EXPECT_LT(em.largest_weight(), 5.0);
  // A soft expert's counts are inside: its weights stay near the true ones (|w| <= 1) without it.
  EXPECT_EQ(soft_free.at_cap(), 0);
  EXPECT_LT(soft_free.largest_weight(), 3.0);
}

TEST(L2Sweep, AtTheRecommendedWeightHiddenDataEmErrsAtMostHalfAsMuchAsMaxEntAndNoMoreThanIrlStar) {
  for (const ExpertKind expert : {ExpertKind::kOptimal, ExpertKind::kSoft}) {
    SCOPED_TRACE(ExpertKindName(expert));
    const L2Point em = L2Runs(expert, L2Method::kHdemExact, kRecommendedL2);
    const L2Point gibbs = L2Runs(expert, L2Method::kHdemGibbs, kRecommendedL2);
    const L2Point maxent = L2Runs(expert, L2Method::kMaxEntDrop, kRecommendedL2);
    const L2Point star = L2Runs(expert, L2Method::kIrlStar, 0.0);
    std::printf("l2, %s expert at L2 %g: mean ILE Hidden Data EM exact %.3f, Gibbs %.3f, MaxEnt %.3f, IRL* %.3f; "
                "a second seed gives the same policy in %d of %d trials\n",
                ExpertKindName(expert), kRecommendedL2, em.mean_ile(), gibbs.mean_ile(), maxent.mean_ile(),
                star.mean_ile(), em.same_policy(), kL2Trials);
    // Measured: optimal expert, mean ILE Hidden Data EM exact 0.540, Gibbs 0.540, MaxEnt 2.502,
    // IRL* 3.188; soft expert 1.408, 1.408, 3.997, 21.135; the second seed agrees in 20 of 20
    // trials for both. The sweep (50 trials): optimal 0.375 / 0.375 / 4.162 / 4.871, soft
    // 2.475 / 2.488 / 8.574 / 20.234; --full (200): optimal 0.532 / 0.540 / 4.508 / 4.493, soft
    // 3.386 / 3.466 / 9.249 / 23.628.
    EXPECT_LE(em.mean_ile(), 0.5 * maxent.mean_ile());
    EXPECT_LE(em.mean_ile(), star.mean_ile());
    EXPECT_LE(gibbs.mean_ile(), 1.25 * em.mean_ile());
    EXPECT_GE(em.same_policy(), kL2Trials - 1);
  }
}

// ---------------------------------------------------------------------------------------------
// R10 (Fig. 7.4), R11 (Fig. 7.8): interacting patrollers, mIRL* against mIRL*+Int
// ---------------------------------------------------------------------------------------------

MultiPatrolTrial FullyObservedPatrol() {
  MultiPatrolTrial setup;
  setup.observability = 1.0;
  setup.trajectories = 4;
  return setup;
}

TEST(R10InteractingPatrollers, ModellingTheInteractionRaisesLbaAndFindsTheEquilibriumPlayed) {
  const MultiPatrolTrial setup = FullyObservedPatrol();
  std::vector<double> plain, weighted, known;
  int identified = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const MultiPatrolOutcome o = RunMultiPatrolTrial(setup, seed);
    ASSERT_EQ(o.status, Status::kOk);
    ASSERT_EQ(o.plain.status, Status::kOk);
    ASSERT_EQ(o.known.status, Status::kOk);
    ASSERT_EQ(o.weighted.status, Status::kOk);
    EXPECT_EQ(o.equilibria, 5);
    EXPECT_GT(o.observed_interacting, 0);
    plain.push_back(o.plain.lba);
    known.push_back(o.known.lba);
    weighted.push_back(o.weighted.lba);
    identified += o.weighted.equilibrium == setup.equilibrium ? 1 : 0;
    std::printf("seed %d: LBA mirl-star %.3f, mirl-star-ne %.3f, mirl-star-int %.3f, equilibrium %d (omega %.3g)\n",
                static_cast<int>(seed), o.plain.lba, o.known.lba, o.weighted.lba, o.weighted.equilibrium,
                o.weighted.omega_true);
  }
  // Fig. 7.4: the interaction-aware learner is more accurate, most of all at full observability.
  EXPECT_GT(Mean(weighted), Mean(plain) + 0.1);
  EXPECT_GT(Mean(known), Mean(plain) + 0.1);
  // Measured: LBA 0.739 (mirl-star), 0.876 (mirl-star-ne), 0.895 (mirl-star-int); the generating
  // equilibrium (Sidestep, Stop) has the largest omega in two of the three trials (in the first,
  // (Sidestep, Turn around)).
  EXPECT_GE(identified, 2);
}

TEST(R11OmegaEntropy, OneEntropyPerIterationBetweenZeroAndLnFive) {
  MultiPatrolTrial setup;
  setup.observability = 0.48;
  setup.run_plain = false;
  setup.run_known = false;
  std::vector<double> first, last;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const MultiPatrolOutcome o = RunMultiPatrolTrial(setup, seed);
    ASSERT_EQ(o.status, Status::kOk);
    ASSERT_EQ(o.weighted.status, Status::kOk);
    ASSERT_EQ(o.weighted.entropy.size(), static_cast<std::size_t>(o.weighted.iterations));
    ASSERT_LE(o.weighted.iterations, setup.max_iterations);  // the 125-iteration limit of section 7.1.5
    for (const double h : o.weighted.entropy) {
      EXPECT_GE(h, 0.0);
      EXPECT_LE(h, std::log(5.0) + 1e-12);
    }
    first.push_back(o.weighted.entropy.front());
    last.push_back(o.weighted.entropy.back());
  }
  std::printf("omega entropy: first iteration %.3f, last %.3f (means of 3; ln 5 = %.3f)\n", Mean(first), Mean(last),
              std::log(5.0));
  // Section 7.1.5 found omega's entropy starts low and rises to a moderate level, not the
  // uniform-first, concentrating-later course the method suggests; so it is here (measured:
  // 0.187 after the first iteration, 1.050 after the last).
  EXPECT_GT(Mean(last), Mean(first) + 0.2);
  EXPECT_LT(Mean(last), std::log(5.0) - 0.5);
}

}  // namespace
}  // namespace irl::experiments
