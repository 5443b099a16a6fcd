// Stress tests of the planning solvers (solvers/*.hpp): rewards of magnitude up to 4e6 (weights up
// to 1e6 on four binary features), discount 0.999, near-deterministic (1 - 1e-12) and
// near-uniform rows, rows of padding slots only, and sizes beyond a workspace. Every call returns
// kOk with finite outputs that satisfy their defining equation, or the documented error status.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "stress_support.hpp"

namespace irl::stress {
namespace {

const char* Name(Transitions t) {
  switch (t) {
    case Transitions::kRandom: return "random";
    case Transitions::kNearDeterministic: return "near-deterministic";
    case Transitions::kNearUniform: return "near-uniform";
  }
  return "?";
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// Q(s, a) for every applicable row, by the Bellman backup written out here.
std::vector<double> Backup(const MdpView& mdp, const std::vector<double>& reward, const std::vector<double>& v,
                           double discount) {
  std::vector<double> q(mdp.sizes.rows(), 0.0);
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      double e = 0.0;
      for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
        e += mdp.Probability(s, a, k) * v[static_cast<std::size_t>(mdp.Next(s, a, k))];
      }
      q[mdp.Row(s, a)] = reward[mdp.Row(s, a)] + discount * e;
    }
  }
  return q;
}

class StressedSolvers : public ::testing::TestWithParam<Transitions> {
 protected:
  RandomProblem Make(std::uint64_t seed) const {
    StressSpec spec;
    spec.transitions = GetParam();
    return MakeStressProblem(seed, spec);
  }
};

TEST_P(StressedSolvers, ValueIterationReachesTheBellmanFixedPointWithHugeRewards) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(::testing::Message() << Name(GetParam()) << " seed " << seed);
    const RandomProblem p = Make(seed);
    const MdpView mdp = p.mdp();
    ASSERT_EQ(ValidateMdp(mdp), Status::kOk);
    ArenaBuffer buffer(ValueIterationWorkspace::Bytes(mdp.num_states()));
    ValueIterationWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
    std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
    std::vector<std::int32_t> pi(v.size());
    ValueIterationSummary summary;
    ASSERT_EQ(SolveValueIteration(mdp, p.reward, {}, w, v, pi, &summary), Status::kOk);
    EXPECT_EQ(summary.termination, Termination::kConverged);
    EXPECT_EQ(FirstNonFinite(v), -1);
    // |V| <= max |R| / (1 - discount) = 1000 max |R|.
    EXPECT_LE(MaxAbs(v), MaxAbs(p.reward) / (1.0 - kSlowDiscount) * (1.0 + 1e-9));
    const std::vector<double> q = Backup(mdp, p.reward, v, mdp.discount);
    double residual = 0.0;
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      const auto su = static_cast<std::size_t>(s);
      ASSERT_TRUE(mdp.IsApplicable(s, pi[su])) << s;
      double best = -std::numeric_limits<double>::infinity();
      for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
        if (mdp.IsApplicable(s, a)) best = std::max(best, q[mdp.Row(s, a)]);
      }
      residual = std::max(residual, std::abs(best - v[su]));
      // The greedy action attains the maximum.
      EXPECT_LE(best - q[mdp.Row(s, pi[su])], 1e-9 * (1.0 + MaxAbs(v))) << s;
    }
    EXPECT_LE(residual, 1e-9 * (1.0 + MaxAbs(v)));
  }
}

TEST_P(StressedSolvers, FiniteHorizonValueIterationStaysFiniteOverALongUndiscountedHorizon) {
  const RandomProblem p = Make(4);
  ASSERT_EQ(p.storage->SetDiscount(1.0), Status::kOk);
  const MdpView mdp = p.mdp();
  constexpr int kHorizon = 300;
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(mdp.num_states()));
  ValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const auto states = static_cast<std::size_t>(mdp.num_states());
  std::vector<double> v(states);
  std::vector<std::int32_t> pi(states * kHorizon);
  ASSERT_EQ(SolveFiniteHorizonValueIteration(mdp, p.reward, kHorizon, w, v, pi), Status::kOk);
  EXPECT_EQ(FirstNonFinite(v), -1);
  EXPECT_LE(MaxAbs(v), kHorizon * MaxAbs(p.reward) * (1.0 + 1e-12));
  for (std::size_t i = 0; i < pi.size(); ++i) {
    ASSERT_TRUE(mdp.IsApplicable(static_cast<std::int32_t>(i % states), pi[i])) << i;
  }
  // A policy array shorter than the horizon needs, and a horizon of 0, are refused.
  std::vector<std::int32_t> short_policy(states * (kHorizon - 1));
  EXPECT_EQ(SolveFiniteHorizonValueIteration(mdp, p.reward, kHorizon, w, v, short_policy), Status::kInvalidArgument);
  EXPECT_EQ(SolveFiniteHorizonValueIteration(mdp, p.reward, 0, w, v, {}), Status::kInvalidArgument);
}

TEST_P(StressedSolvers, SoftValueIterationSatisfiesTheSoftBellmanEquationWithHugeRewards) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(::testing::Message() << Name(GetParam()) << " seed " << seed);
    const RandomProblem p = Make(seed);
    const MdpView mdp = p.mdp();
    ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
    SoftValueIterationWorkspace w;
    ASSERT_EQ(w.Create(buffer.arena, mdp.num_states(), mdp.num_actions()), Status::kOk);
    std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
    std::vector<double> pi(mdp.sizes.rows());
    SoftValueIterationSummary summary;
    ASSERT_EQ(SolveSoftValueIteration(mdp, p.reward, {}, w, v, pi, &summary), Status::kOk);
    EXPECT_EQ(summary.termination, Termination::kConverged);
    EXPECT_EQ(FirstNonFinite(v), -1);
    EXPECT_EQ(FirstNonFinite(pi), -1);
    const std::vector<double> q = Backup(mdp, p.reward, v, mdp.discount);
    double residual = 0.0;
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      double best = -std::numeric_limits<double>::infinity();
      for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
        if (mdp.IsApplicable(s, a)) best = std::max(best, q[mdp.Row(s, a)]);
      }
      double total = 0.0;
      double mass = 0.0;
      for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
        const double x = pi[mdp.Row(s, a)];
        if (!mdp.IsApplicable(s, a)) {
          EXPECT_EQ(x, 0.0) << s << " " << a;
          continue;
        }
        EXPECT_GE(x, 0.0);
        total += std::exp(q[mdp.Row(s, a)] - best);
        mass += x;
      }
      EXPECT_NEAR(mass, 1.0, 1e-12) << s;
      residual = std::max(residual, std::abs(best + std::log(total) - v[static_cast<std::size_t>(s)]));
    }
    EXPECT_LE(residual, 1e-9 * (1.0 + MaxAbs(v)));
  }
}

TEST_P(StressedSolvers, FiniteHorizonSoftValueIterationGivesDistributionsAtEveryStep) {
  const RandomProblem p = Make(5);
  const MdpView mdp = p.mdp();
  constexpr int kHorizon = 200;
  ArenaBuffer buffer(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
  SoftValueIterationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states(), mdp.num_actions()), Status::kOk);
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> pi(mdp.sizes.rows() * kHorizon);
  for (const double discount : {1.0, kSlowDiscount}) {
    SCOPED_TRACE(::testing::Message() << Name(GetParam()) << " discount " << discount);
    ASSERT_EQ(SolveFiniteHorizonSoftValueIteration(mdp, p.reward, kHorizon, discount, w, v, pi), Status::kOk);
    EXPECT_EQ(FirstNonFinite(v), -1);
    EXPECT_EQ(FirstNonFinite(pi), -1);
    // V_0 lies between horizon x (min R) and horizon x (max R + log A).
    EXPECT_LE(MaxAbs(v), kHorizon * (MaxAbs(p.reward) + std::log(4.0)));
    for (std::size_t row0 = 0; row0 < pi.size(); row0 += 4) {
      const double mass = pi[row0] + pi[row0 + 1] + pi[row0 + 2] + pi[row0 + 3];
      ASSERT_NEAR(mass, 1.0, 1e-12) << row0;
    }
  }
  EXPECT_EQ(SolveFiniteHorizonSoftValueIteration(mdp, p.reward, kHorizon, 1.0 + 1e-9, w, v, pi),
            Status::kInvalidArgument);
}

TEST_P(StressedSolvers, ExactPolicyEvaluationSolvesTheLinearSystemAtDiscount0999) {
  const RandomProblem p = Make(6);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(PolicyEvaluationWorkspace::Bytes(mdp.num_states()));
  PolicyEvaluationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const std::vector<double> pi = UniformPolicy(mdp);
  std::vector<double> v(static_cast<std::size_t>(mdp.num_states()));
  ASSERT_EQ(EvaluatePolicy(mdp, p.reward, pi, w, v), Status::kOk);
  EXPECT_EQ(FirstNonFinite(v), -1);
  const std::vector<double> q = Backup(mdp, p.reward, v, mdp.discount);
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    double expected = 0.0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) expected += pi[mdp.Row(s, a)] * q[mdp.Row(s, a)];
    EXPECT_NEAR(expected, v[static_cast<std::size_t>(s)], 1e-7 * (1.0 + MaxAbs(v))) << s;
  }
}

TEST_P(StressedSolvers, DiscountedVisitationSumsToOneOverOneMinusTheDiscount) {
  const RandomProblem p = Make(7);
  const MdpView mdp = p.mdp();
  ArenaBuffer buffer(VisitationWorkspace::Bytes(mdp.num_states()));
  VisitationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const std::vector<double> pi = UniformPolicy(mdp);
  std::vector<double> mu(static_cast<std::size_t>(mdp.num_states()));
  VisitationSummary summary;
  ASSERT_EQ(ComputeDiscountedVisitation(mdp, pi, {}, w, mu, &summary), Status::kOk);
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_EQ(FirstNonFinite(mu), -1);
  double total = 0.0;
  for (const double m : mu) {
    EXPECT_GE(m, 0.0);
    total += m;
  }
  // The iterates rise to the fixed point from below. Stopping at a largest change of
  // tolerance (1 + max mu) <= 1e-12 x 1001 per state leaves at most S x that x 0.999 / (1 -
  // 0.999) = 12 x 1.001e-9 x 999 = 1.2e-5 of the total still to come.
  EXPECT_LE(total, 1000.0 + 1e-9);
  EXPECT_GE(total, 1000.0 - 1.2e-5);
}

TEST_P(StressedSolvers, HorizonVisitationAndExpectedCountsStayInRangeOverLongHorizons) {
  const RandomProblem p = Make(8);
  const MdpView mdp = p.mdp();
  constexpr int kHorizon = 500;
  ArenaBuffer buffer(VisitationWorkspace::Bytes(mdp.num_states()));
  VisitationWorkspace w;
  ASSERT_EQ(w.Create(buffer.arena, mdp.num_states()), Status::kOk);
  const std::vector<double> pi = UniformPolicy(mdp);
  const auto states = static_cast<std::size_t>(mdp.num_states());
  std::vector<double> mu(states);
  std::vector<double> per_step(states * kHorizon);
  ASSERT_EQ(ComputeHorizonVisitation(mdp, pi, kHorizon, {}, w, mu, per_step), Status::kOk);
  double total = 0.0;
  for (const double m : mu) total += m;
  EXPECT_NEAR(total, kHorizon, 1e-9 * kHorizon);
  for (int t = 0; t < kHorizon; t += 99) {
    double step_mass = 0.0;
    for (std::size_t s = 0; s < states; ++s) step_mass += per_step[static_cast<std::size_t>(t) * states + s];
    EXPECT_NEAR(step_mass, 1.0, 1e-12) << t;
  }
  // Binary features: each expected count is in [0, horizon].
  std::vector<double> counts(4);
  ASSERT_EQ(ExpectedFeatureCountsOverHorizon(mdp, pi, kHorizon, {}, {}, w, counts), Status::kOk);
  for (const double c : counts) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, kHorizon * (1.0 + 1e-12));
  }
}

TEST(StressedSolversErrors, RefuseDiscountOneAndSmallWorkspacesWithTheirDocumentedStatus) {
  StressSpec spec;
  const RandomProblem p = MakeStressProblem(9, spec);
  const MdpView mdp = p.mdp();
  const auto states = static_cast<std::size_t>(mdp.num_states());
  ArenaBuffer buffer(ValueIterationWorkspace::Bytes(mdp.num_states() - 1) +
                     SoftValueIterationWorkspace::Bytes(mdp.num_states() - 1, mdp.num_actions()) +
                     VisitationWorkspace::Bytes(mdp.num_states() - 1));
  ValueIterationWorkspace vw;
  SoftValueIterationWorkspace sw;
  VisitationWorkspace mw;
  ASSERT_EQ(vw.Create(buffer.arena, mdp.num_states() - 1), Status::kOk);
  ASSERT_EQ(sw.Create(buffer.arena, mdp.num_states() - 1, mdp.num_actions()), Status::kOk);
  ASSERT_EQ(mw.Create(buffer.arena, mdp.num_states() - 1), Status::kOk);
  std::vector<double> v(states);
  std::vector<double> pi(mdp.sizes.rows());
  std::vector<std::int32_t> hard(states);
  EXPECT_EQ(SolveValueIteration(mdp, p.reward, {}, vw, v, hard, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(SolveSoftValueIteration(mdp, p.reward, {}, sw, v, pi, nullptr), Status::kCapacityExceeded);
  EXPECT_EQ(ComputeDiscountedVisitation(mdp, UniformPolicy(mdp), {}, mw, v, nullptr), Status::kCapacityExceeded);
  std::vector<std::int32_t> fh(states * 3);
  EXPECT_EQ(SolveFiniteHorizonValueIteration(mdp, p.reward, 3, vw, v, fh), Status::kCapacityExceeded);
  // The discounted solvers need discount < 1.
  ASSERT_EQ(p.storage->SetDiscount(1.0), Status::kOk);
  ArenaBuffer full(ValueIterationWorkspace::Bytes(mdp.num_states()));
  ValueIterationWorkspace fw;
  ASSERT_EQ(fw.Create(full.arena, mdp.num_states()), Status::kOk);
  EXPECT_EQ(SolveValueIteration(p.mdp(), p.reward, {}, fw, v, hard, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(FirstNonFinite(v), -1);
}

INSTANTIATE_TEST_SUITE_P(AllRowKinds, StressedSolvers,
                         ::testing::Values(Transitions::kRandom, Transitions::kNearDeterministic,
                                           Transitions::kNearUniform),
                         [](const ::testing::TestParamInfo<Transitions>& info) {
                           switch (info.param) {
                             case Transitions::kRandom: return std::string("Random");
                             case Transitions::kNearDeterministic: return std::string("NearDeterministic");
                             case Transitions::kNearUniform: return std::string("NearUniform");
                           }
                           return std::string("Unknown");
                         });

}  // namespace
}  // namespace irl::stress
