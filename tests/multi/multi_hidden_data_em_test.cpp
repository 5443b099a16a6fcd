// Multi-agent Hidden Data EM on the corridor: the sampled E-steps against the exact one, and
// the learner against single-agent Hidden Data EM that ignores the interaction.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "multi_support.hpp"

namespace irl {
namespace {

using testing::CorridorWorld;
using testing::JointSet;
using testing::kSidestep;
using testing::kStop;
using testing::kTurnAround;

constexpr std::array<std::int32_t, 2> kProfile{kTurnAround, kSidestep};

std::array<double, testing::kCorridorFeatures> Scaled(double scale) {
  auto w = testing::CorridorWeights();
  for (double& x : w) x *= scale;
  return w;
}

/// Soft policies of the true weights times `scale`, the E-step's model (a small scale makes the
/// agents erratic, so that a hidden stretch has many likely completions).
std::vector<std::vector<double>> SoftPolicies(const CorridorWorld& world, double scale) {
  std::vector<std::vector<double>> out;
  for (const MdpView& mdp : world.mdps) {
    testing::ArenaBuffer b(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
    SoftValueIterationWorkspace sw;
    std::vector<double> reward(mdp.sizes.rows()), values(static_cast<std::size_t>(mdp.num_states())),
        policy(mdp.sizes.rows());
    if (sw.Create(b.arena, mdp.num_states(), mdp.num_actions()) != Status::kOk ||
        ComputeReward(mdp, Scaled(scale), reward) != Status::kOk ||
        SolveSoftValueIteration(mdp, reward, {}, sw, values, policy, nullptr) != Status::kOk) {
      return {};
    }
    out.push_back(policy);
  }
  return out;
}

/// SoftPolicies, with each agent's sampler prepared to draw from them (empty on a failure).
std::vector<std::vector<double>> SoftExperts(CorridorWorld& world, double scale) {
  auto policies = SoftPolicies(world, scale);
  for (std::size_t i = 0; i < policies.size(); ++i) {
    if (PrepareSampling(world.mdps[i], policies[i], {}, world.samplers[i]) != Status::kOk) return {};
  }
  return policies;
}

/// The N x S candidate mask of both agents: states [first, end) may complete a hidden step.
std::vector<std::uint8_t> HiddenStates(int first, int end) {
  std::vector<std::uint8_t> mask(2 * testing::kCorridorStates, 0);
  for (int i = 0; i < 2; ++i) {
    for (int st = first; st < end; ++st) mask[static_cast<std::size_t>(i * testing::kCorridorStates + st)] = 1;
  }
  return mask;
}

struct EStepResult {
  Status status = Status::kOk;
  std::vector<double> counts;  // both agents' feature counts, agent 0's first
  std::vector<double> start;   // both agents' start distributions
  std::vector<double> posterior;  // of the equilibrium (1 when it is given)
  MultiHiddenDataEmSummary summary;
};

EStepResult RunEStep(const CorridorWorld& world, const JointSet& set, const std::vector<std::vector<double>>& policies,
                     MultiHiddenDataEmOptions options) {
  EStepResult r;
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MultiHiddenDataEmCapacity c;
  c.agents = 2;
  c.horizon = 64;
  c.block_candidates = 48 * 48 * 48;
  c.joint_trajectories = static_cast<std::size_t>(set.size()) / 2;
  c.equilibria = 5;
  c.joint_codes = JointChainCodes(2, testing::kCorridorStates, world.model().length);
  c.interaction_length = world.model().length;
  testing::ArenaBuffer buffer(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  auto w = std::make_unique<MultiHiddenDataEmWorkspace>();
  r.status = w->Create(buffer.arena, sizes, c);
  if (r.status != Status::kOk) return r;
  options.equilibrium = kProfile;
  const std::array<std::span<const double>, 2> pi{policies[0], policies[1]};
  r.status = detail::JointExpectation(world.model(), world.mdps, set, pi, options, options.m_step, 0, *w, r.summary);
  for (int i = 0; i < 2; ++i) {
    r.counts.insert(r.counts.end(), w->stats[i].feature_counts.begin(), w->stats[i].feature_counts.end());
    r.start.insert(r.start.end(), w->stats[i].start.begin(), w->stats[i].start.end());
  }
  const std::size_t e = options.equilibria.empty() ? 1 : options.equilibria.size() / 2;
  r.posterior.assign(w->posterior.begin(), w->posterior.begin() + static_cast<std::ptrdiff_t>(e));
  return r;
}

double MaxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

TEST(MultiAgentEStep, EverySamplerAgreesWithTheExactEStepAndTheMovesMatter) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto policies = SoftExperts(world, 0.3);
  ASSERT_EQ(policies.size(), 2u);
  // One joint trajectory of 10 steps from the erratic experts with cells 3 to 5, where they
  // meet, hidden: the first seed whose trajectory has 4 hidden steps in all (18^4 = 104976
  // completions) in which the agents interact.
  auto set = std::make_unique<JointSet>();
  const std::array<int, 3> hidden{3, 4, 5};
  int hidden_steps = 0;
  std::uint64_t seed = 0;
  std::vector<std::uint8_t> flags;
  bool interacting = false;
  while (hidden_steps != 4 || !interacting) {
    ASSERT_LT(++seed, 2000u);
    auto complete = std::make_unique<JointSet>();
    ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 10, seed, {}, *complete), Status::kOk);
    flags.assign(static_cast<std::size_t>(complete->total_steps()), 0);
    ASSERT_EQ(MarkObservedInteractions(world.model(), *complete, flags), Status::kOk);
    interacting = false;
    for (const std::uint8_t f : flags) interacting = interacting || f != 0;
    ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 10, seed, hidden, *set), Status::kOk);
    hidden_steps = 0;
    for (std::int32_t k = 0; k < set->size(); ++k) {
      for (const Step& x : set->Trajectory(k)) hidden_steps += x.state_observed() ? 0 : 1;
    }
  }
  const std::vector<std::uint8_t> mask = HiddenStates(6, 12);
  MultiHiddenDataEmOptions options;
  options.hidden_candidates = mask;
  options.e_step = JointEStep::kEnumeration;
  const EStepResult exact = RunEStep(world, *set, policies, options);
  ASSERT_EQ(exact.status, Status::kOk);
  options.e_step = JointEStep::kGibbs;
  options.gibbs.samples = 3000;
  options.gibbs.chains = 2;
  for (int run = 0; run < 6; ++run) {
    // The five samplers, then blocked Gibbs with whole-part proposals.
    const JointSampler sampler = run == 5 ? JointSampler::kBlocked : static_cast<JointSampler>(run);
    options.gibbs.sampler = sampler;
    options.gibbs.agent_proposals = run == 5 ? 1 : 0;
    options.gibbs.move = true;
    const EStepResult sampled = RunEStep(world, *set, policies, options);
    if (run == 5) {
      // Those taken must keep the chain's distribution, which the comparison below checks.
      std::printf("whole-part proposals: %lld of %lld accepted\n", static_cast<long long>(sampled.summary.accepted),
                  static_cast<long long>(sampled.summary.proposals));
      EXPECT_GT(sampled.summary.accepted, 0);
    }
    ASSERT_EQ(sampled.status, Status::kOk);
    options.gibbs.move = false;
    const EStepResult still = RunEStep(world, *set, policies, options);
    ASSERT_EQ(still.status, Status::kOk);
    const double moving = MaxDifference(sampled.counts, exact.counts);
    const double standing = MaxDifference(still.counts, exact.counts);
    std::printf("seed %d, run %d: %d hidden steps, max difference to the exact counts %.4f (moves) %.4f (start only)\n",
                static_cast<int>(seed), run, hidden_steps, moving, standing);
    EXPECT_LT(moving, 0.05) << run;
    EXPECT_GT(standing, 3.0 * moving) << run;
  }
}

double Lba(const CorridorWorld& world, std::size_t agent, std::span<const double> stochastic) {
  const MdpView& mdp = world.mdps[agent];
  testing::ArenaBuffer mb(MetricsWorkspace::Bytes(mdp.num_states(), mdp.num_actions(), PolicyEvaluationMethod::kDense));
  MetricsWorkspace mw;
  std::vector<double> reward(mdp.sizes.rows());
  LearningMetrics m;
  if (mw.Create(mb.arena, mdp.num_states(), mdp.num_actions(), PolicyEvaluationMethod::kDense) != Status::kOk ||
      ComputeReward(mdp, testing::CorridorWeights(), reward) != Status::kOk ||
      EvaluateLearnedPolicy(mdp, reward, stochastic, mw, &m) != Status::kOk) {
    return -1.0;
  }
  return m.lba;
}

struct Learned {
  Status status = Status::kOk;
  double lba = 0.0;  // mean over the agents
  MultiHiddenDataEmSummary summary;
  std::vector<double> posterior;  // with the equilibrium learned
};

constexpr std::array<std::int32_t, 10> kEquilibria = {0, 0, 0, 1, 0, 2, 1, 0, 2, 0};

Learned LearnJoint(const CorridorWorld& world, const JointSet& set, std::span<const std::uint8_t> mask,
                   JointSampler sampler, std::span<const std::int32_t> equilibria = {}, int iterations = 15) {
  Learned out;
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MultiHiddenDataEmCapacity c;
  c.agents = 2;
  c.horizon = 64;
  c.block_candidates = 48 * 48;
  c.joint_trajectories = static_cast<std::size_t>(set.size()) / 2;
  c.equilibria = 5;
  testing::ArenaBuffer buffer(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  auto w = std::make_unique<MultiHiddenDataEmWorkspace>();
  out.status = w->Create(buffer.arena, sizes, c);
  if (out.status != Status::kOk) return out;
  MultiHiddenDataEmOptions options;
  options.equilibrium = kProfile;
  options.hidden_candidates = mask;
  options.gibbs.sampler = sampler;
  options.gibbs.samples = 50;
  options.gibbs.burn_in = 10;
  options.gibbs.chains = 1;
  options.max_iterations = iterations;
  options.equilibria = equilibria;
  std::vector<double> weights(2 * testing::kCorridorFeatures);
  out.status = SolveMultiHiddenDataEm(world.model(), world.mdps, set, options, *w, weights, &out.summary);
  if (out.status != Status::kOk) return out;
  out.posterior.assign(w->posterior.begin(), w->posterior.begin() + static_cast<std::ptrdiff_t>(equilibria.size() / 2));
  for (std::size_t i = 0; i < 2; ++i) out.lba += Lba(world, i, w->policy(i, z.rows())) / 2.0;
  return out;
}

Learned LearnEachAlone(const CorridorWorld& world, const JointSet& set, std::span<const std::uint8_t> mask) {
  Learned out;
  const MdpSizes z = world.mdps[0].sizes;
  for (std::int32_t i = 0; i < 2; ++i) {
    auto part = std::make_unique<JointSet>();
    out.status = CopyAgentTrajectories(set, i, *part);
    if (out.status != Status::kOk) return out;
    testing::ArenaBuffer buffer(HiddenDataEmWorkspace::Bytes(z, 64));
    HiddenDataEmWorkspace w;
    out.status = w.Create(buffer.arena, z, 64);
    if (out.status != Status::kOk) return out;
    HiddenDataEmOptions options;
    options.e_step = EStepMethod::kForwardBackward;
    options.m_step.policy = MaxEntPolicy::kStationary;
    options.hidden_candidates = mask.subspan(static_cast<std::size_t>(i) * testing::kCorridorStates, testing::kCorridorStates);
    options.initial_weight_range = 0.0;
    std::vector<double> weights(testing::kCorridorFeatures);
    out.status = SolveHiddenDataEm(world.mdps[static_cast<std::size_t>(i)], *part, options, w, weights, nullptr);
    if (out.status != Status::kOk) return out;
    out.lba += Lba(world, static_cast<std::size_t>(i), w.maxent.policy.first(z.rows())) / 2.0;
  }
  return out;
}

TEST(MultiAgentHiddenDataEm, EverySamplerLearnsBothPatrollersOfTheCorridor) {
  // The end cells hidden, the interactions in the middle seen. On this small problem
  // single-agent Hidden Data EM, which ignores the interaction, also reaches LBA 1 (measured,
  // seeds 1 to 4): the corridor shows the learner works, not that modelling the interaction
  // pays; that comparison is R13's, on the patrol map.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  std::vector<std::uint8_t> mask(2 * testing::kCorridorStates, 0);
  const std::array<int, 2> hidden{0, 7};
  for (int i = 0; i < 2; ++i) {
    for (const int cell : hidden) {
      mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell)] = 1;
      mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell + 1)] = 1;
    }
  }
  auto set = std::make_unique<JointSet>();
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 10, 40, 1, hidden, *set), Status::kOk);
  for (const JointSampler sampler : {JointSampler::kGibbs, JointSampler::kBlocked, JointSampler::kAgentsBlocked,
                                     JointSampler::kMultiStepBlocked}) {
    const Learned joint = LearnJoint(world, *set, mask, sampler);
    ASSERT_EQ(joint.status, Status::kOk);
    EXPECT_GE(joint.lba, 0.95) << static_cast<int>(sampler);
    EXPECT_GT(joint.summary.draws, 0);
    EXPECT_GE(joint.summary.iterations, 2);
  }
  const Learned alone = LearnEachAlone(world, *set, mask);
  ASSERT_EQ(alone.status, Status::kOk);
  EXPECT_GE(alone.lba, 0.95);
}

TEST(MultiAgentHiddenDataEm, LearnsTheEquilibriumPlayedWhereTheMeetingsAreSeen) {
  // Beyond the dissertation (section 8.1): the equilibrium in use as a latent variable. Each of
  // Table 6.1's five (rows and columns Sidestep, Turn around, Stop) generates 10 joint
  // trajectories of 40 steps; the learner is given all five. With the meetings in view (nothing
  // hidden, or the end cells hidden) it finds the one played every time; with the middle cells,
  // where the patrollers meet, hidden, it cannot always (measured: 3 of 5; it takes (Sidestep,
  // Sidestep) for (Sidestep, Stop) and for (Stop, Sidestep)).
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const std::vector<std::vector<int>> levels = {{}, {0, 7}, {3, 4}};
  std::vector<int> found(levels.size(), 0);
  for (std::size_t level = 0; level < levels.size(); ++level) {
    const std::vector<int>& hidden = levels[level];
    std::vector<std::uint8_t> mask(2 * testing::kCorridorStates, hidden.empty() ? 1 : 0);
    for (int i = 0; i < 2 && !hidden.empty(); ++i) {
      for (const int cell : hidden) {
        mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell)] = 1;
        mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell + 1)] = 1;
      }
    }
    for (std::int32_t g = 0; g < 5; ++g) {
      const std::span<const std::int32_t> truth(kEquilibria.data() + 2 * g, 2);
      auto set = std::make_unique<JointSet>();
      ASSERT_EQ(testing::SampleCorridor(world, truth, 10, 40, 200 + static_cast<std::uint64_t>(g), hidden, *set),
                Status::kOk);
      const Learned l = LearnJoint(world, *set, mask, JointSampler::kBlocked, kEquilibria, 3);
      ASSERT_EQ(l.status, Status::kOk);
      double total = 0.0;
      for (const double p : l.posterior) total += p;
      EXPECT_NEAR(total, 1.0, 1e-9);
      found[level] += l.summary.equilibrium == g ? 1 : 0;
    }
    std::printf("%zu cells hidden: the equilibrium played found in %d of 5\n", hidden.size(), found[level]);
  }
  EXPECT_EQ(found[0], 5);
  EXPECT_EQ(found[1], 5);
  EXPECT_GE(found[2], 1);
}

TEST(MultiAgentEStep, TheSampledEquilibriumPosteriorIsTheExactOne) {
  // The E-step problem of the sampler test, the equilibrium among the five learned: the chain's
  // frequency of each equilibrium against the exact posterior.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto policies = SoftExperts(world, 0.3);
  ASSERT_EQ(policies.size(), 2u);
  auto set = std::make_unique<JointSet>();
  const std::array<int, 3> hidden{3, 4, 5};
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 10, 48, hidden, *set), Status::kOk);
  const std::vector<std::uint8_t> mask = HiddenStates(6, 12);
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MultiHiddenDataEmCapacity c;
  c.agents = 2;
  c.horizon = 16;
  c.block_candidates = 48 * 48;
  c.equilibria = 5;
  testing::ArenaBuffer buffer(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  auto w = std::make_unique<MultiHiddenDataEmWorkspace>();
  ASSERT_EQ(w->Create(buffer.arena, sizes, c), Status::kOk);
  MultiHiddenDataEmOptions options;
  options.equilibria = kEquilibria;
  options.hidden_candidates = mask;
  const std::array<std::span<const double>, 2> pi{policies[0], policies[1]};
  MultiHiddenDataEmSummary summary;
  options.e_step = JointEStep::kEnumeration;
  ASSERT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *w, summary),
            Status::kOk);
  const std::vector<double> exact(w->posterior.begin(), w->posterior.begin() + 5);
  options.e_step = JointEStep::kForwardBackward;
  EXPECT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *w, summary),
            Status::kCapacityExceeded);  // no codes in the capacity
  {
    MultiHiddenDataEmCapacity with = c;
    with.joint_codes = JointChainCodes(2, testing::kCorridorStates, world.model().length);
    testing::ArenaBuffer room(MultiHiddenDataEmWorkspace::Bytes(sizes, with));
    auto fb = std::make_unique<MultiHiddenDataEmWorkspace>();
    ASSERT_EQ(fb->Create(room.arena, sizes, with), Status::kOk);
    ASSERT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *fb, summary),
              Status::kOk);
    const std::vector<double> smoothed(fb->posterior.begin(), fb->posterior.begin() + 5);
    EXPECT_LT(MaxDifference(exact, smoothed), 1e-12);
  }
  options.e_step = JointEStep::kGibbs;
  options.gibbs.samples = 3000;
  ASSERT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *w, summary),
            Status::kOk);
  const std::vector<double> sampled(w->posterior.begin(), w->posterior.begin() + 5);
  std::printf("posterior of the equilibrium, exact:");
  for (const double p : exact) std::printf(" %.3f", p);
  std::printf("; sampled:");
  for (const double p : sampled) std::printf(" %.3f", p);
  std::printf("\n");
  EXPECT_LT(MaxDifference(exact, sampled), 0.05);
  EXPECT_GT(exact[static_cast<std::size_t>(std::max_element(exact.begin(), exact.end()) - exact.begin())], 0.3);
}

std::uint64_t Digest(const EStepResult& r) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](double x) {
    std::uint64_t b = 0;
    std::memcpy(&b, &x, sizeof b);
    for (int k = 0; k < 8; ++k) {
      h ^= (b >> (8 * k)) & 0xFF;
      h *= 1099511628211ULL;
    }
  };
  for (const double x : r.counts) mix(x);
  for (const double x : r.start) mix(x);
  mix(static_cast<double>(r.summary.draws));
  return h;
}

std::vector<std::uint64_t> SamplerDigests() {
  CorridorWorld world;
  std::vector<std::uint64_t> out;
  if (!world.ok) return out;
  const auto policies = SoftExperts(world, 0.5);
  auto set = std::make_unique<JointSet>();
  const std::array<int, 3> hidden{2, 3, 4};
  if (testing::SampleCorridor(world, kProfile, 6, 30, 5, hidden, *set) != Status::kOk) return out;
  const std::vector<std::uint8_t> mask = HiddenStates(4, 10);
  for (const JointSampler sampler : {JointSampler::kGibbs, JointSampler::kBlocked, JointSampler::kAgentsBlocked,
                                     JointSampler::kMultiStepBlocked}) {
    MultiHiddenDataEmOptions options;
    options.e_step = JointEStep::kGibbs;
    options.gibbs.sampler = sampler;
    options.gibbs.burn_in = 5;
    options.gibbs.samples = 20;
    options.gibbs.seed = 3;
    options.hidden_candidates = mask;
    const EStepResult r = RunEStep(world, *set, policies, options);
    if (r.status != Status::kOk) return {};
    out.push_back(Digest(r));
  }
  return out;
}

TEST(MultiAgentEStep, EverySamplerDrawsWhatItDrewBeforeItsDrawsSkippedUnreachableCandidates) {
  // Blocked draws give a candidate state the agent cannot enter from its previous step weight 0
  // without replaying it, stop a replay at the first impossible step, and look the candidate
  // states up; the chain's start keeps checkpointed messages. None of it may change a draw:
  // these digests of each sampler's E-step (both agents' expected counts and start
  // distributions, and the blocks drawn, bit for bit) were computed by the E-step as it was
  // before those changes, which replayed every candidate and stored every forward weight.
  const std::vector<std::uint64_t> before{0xf58d12b65891cf4fULL, 0x08a4ee183ab9ebf1ULL, 0x96b2afe5705240a9ULL,
                                          0xea86d98ca179c144ULL};
  EXPECT_EQ(SamplerDigests(), before);
}

/// The chain start's draw written plainly: every forward weight alpha_t(s, a) stored (H S A),
/// then backward sampling with the integer sampler. DrawAgentStart keeps only sqrt(H) messages
/// and recomputes the rest; with the same random numbers it must draw the same completion.
std::vector<Step> ReferenceStartDraw(const MdpView& mdp, std::span<const double> pi, std::span<const Step> part,
                                     std::span<const std::uint8_t> mask, std::size_t agent, double floor, Rng& rng) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const std::size_t rows = mdp.sizes.rows();
  const std::size_t length = part.size();
  std::vector<double> alpha(length * rows, 0.0), message(states), weights(rows);
  std::vector<std::uint32_t> thresholds(rows);
  for (std::size_t t = 0; t < length; ++t) {
    if (t == 0) {
      for (std::size_t st = 0; st < states; ++st) message[st] = part[0].state_observed() ? 1.0 : mdp.initial[st];
    } else {
      std::fill(message.begin(), message.end(), 0.0);
      for (std::size_t r = 0; r < rows; ++r) {
        const double before = alpha[(t - 1) * rows + r];
        if (before == 0.0) continue;
        const auto st = static_cast<std::int32_t>(r / actions);
        const auto a = static_cast<std::int32_t>(r % actions);
        for (int k = 0; k < mdp.SuccessorCount(st, a); ++k) {
          message[static_cast<std::size_t>(mdp.Next(st, a, k))] += before * mdp.Probability(st, a, k);
        }
        message[static_cast<std::size_t>(st)] += before * detail::kStayWeight;
      }
    }
    double total = 0.0;
    for (std::size_t r = 0; r < rows; ++r) {
      const auto st = static_cast<std::int32_t>(r / actions);
      const auto a = static_cast<std::int32_t>(r % actions);
      const Step& y = part[t];
      const bool allowed = (y.state_observed() ? st == y.state : mask[agent * states + static_cast<std::size_t>(st)] != 0) &&
                           (!y.action_observed() || a == y.action) && mdp.IsApplicable(st, a);
      alpha[t * rows + r] = allowed ? message[static_cast<std::size_t>(st)] * (pi[r] + floor) : 0.0;
      total += alpha[t * rows + r];
    }
    for (std::size_t r = 0; r < rows; ++r) alpha[t * rows + r] /= total;
  }
  std::vector<Step> out(length);
  for (std::size_t t = length; t-- > 0;) {
    for (std::size_t r = 0; r < rows; ++r) {
      double v = alpha[t * rows + r];
      if (v != 0.0 && t + 1 < length) {
        const auto st = static_cast<std::int32_t>(r / actions);
        const std::int32_t next = out[t + 1].state;
        v *= mdp.Transition(st, static_cast<std::int32_t>(r % actions), next) + (next == st ? detail::kStayWeight : 0.0);
      }
      weights[r] = v;
    }
    if (QuantiseWeights(weights, thresholds) != Status::kOk) return {};
    const std::size_t r = SampleQuantised(thresholds, rng);
    out[t] = Step{static_cast<std::int32_t>(r / actions), static_cast<std::int32_t>(r % actions)};
  }
  return out;
}

TEST(MultiAgentEStep, TheChainStartKeepsSqrtHorizonMessagesAndDrawsWhatTheFullFilterDraws) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto policies = SoftExperts(world, 0.5);
  ASSERT_EQ(policies.size(), 2u);
  auto set = std::make_unique<JointSet>();
  const std::array<int, 3> hidden{2, 3, 4};
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 40, 11, hidden, *set), Status::kOk);
  const std::vector<std::uint8_t> mask = HiddenStates(4, 10);  // cells 2 to 4
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  const std::array<std::span<const double>, 2> pi{policies[0], policies[1]};
  int draws = 0, differing_draws = 0;
  // Capacities that are a square (36: segments of 6) and not (40: of 7), and part lengths that
  // end inside a segment, on its last step and on its first.
  for (const int horizon : {36, 40}) {
    MultiHiddenDataEmCapacity c;
    c.agents = 2;
    c.horizon = horizon;
    testing::ArenaBuffer buffer(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
    auto w = std::make_unique<MultiHiddenDataEmWorkspace>();
    ASSERT_EQ(w->Create(buffer.arena, sizes, c), Status::kOk);
    const std::size_t segment = StartSegment(static_cast<std::size_t>(horizon));
    EXPECT_EQ(segment, horizon == 36 ? 6u : 7u);
    EXPECT_EQ(w->alpha.size(), (StartCheckpoints(static_cast<std::size_t>(horizon)) + segment) * testing::kCorridorStates);
    for (const std::size_t length : {std::size_t{1}, std::size_t{6}, std::size_t{7}, std::size_t{8}, std::size_t{23},
                                     static_cast<std::size_t>(horizon)}) {
      for (std::size_t agent = 0; agent < 2; ++agent) {
        const std::span<const Step> part = set->Trajectory(static_cast<std::int32_t>(agent)).first(length);
        detail::JointChain chain;
        chain.mdps = world.mdps;
        chain.policies = pi;
        chain.w = w.get();
        chain.width = 2;
        chain.horizon = length;
        chain.lengths[0] = chain.lengths[1] = length;
        chain.floor = 1e-12;
        for (std::uint64_t seed = 1; seed <= 20; ++seed) {
          Rng a(seed), b(seed);
          ASSERT_EQ(detail::DrawAgentStart(chain, agent, part, mask, a), Status::kOk);
          const std::vector<Step> expected = ReferenceStartDraw(world.mdps[agent], pi[agent], part, mask, agent, 1e-12, b);
          ASSERT_EQ(expected.size(), length);
          bool same = true;
          for (std::size_t t = 0; t < length; ++t) {
            same = same && chain.X(agent, t).state == expected[t].state && chain.X(agent, t).action == expected[t].action;
          }
          ++draws;
          differing_draws += same ? 0 : 1;
          EXPECT_EQ(a.NextU32(), b.NextU32()) << "the two draws used different amounts of randomness";
        }
      }
    }
  }
  std::printf("%d chain starts, %d differing from the full filter's\n", draws, differing_draws);
  EXPECT_EQ(draws, 2 * 6 * 2 * 20);
  EXPECT_EQ(differing_draws, 0);
}

TEST(MultiAgentEStep, StartsWhereAFailedInteractionMoveLeftAnAgentInPlace) {
  // Moves that always succeed: only an interaction's failed move (completion 0.5) leaves an
  // agent where it was, so a chain started from each agent's own MDP alone could not explain
  // the observed steps where that happened.
  CorridorWorld world(2, 1.0);
  ASSERT_TRUE(world.ok);
  auto set = std::make_unique<JointSet>();
  const std::array<int, 2> hidden{0, 7};
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 10, 40, 7, hidden, *set), Status::kOk);
  int stays = 0;  // observed steps that stay put after Forward or Turn
  for (std::int32_t k = 0; k < set->size(); ++k) {
    const std::span<const Step> steps = set->Trajectory(k);
    for (std::size_t t = 0; t + 1 < steps.size(); ++t) {
      const bool moving = steps[t].action == 0 || steps[t].action == 1;
      const bool wall = steps[t].action == 0 && (steps[t].state == 2 * (testing::kCells - 1) || steps[t].state == 1);
      stays += steps[t].state_observed() && steps[t + 1].state == steps[t].state && moving && !wall ? 1 : 0;
    }
  }
  ASSERT_GT(stays, 0);
  std::vector<std::uint8_t> mask(2 * testing::kCorridorStates, 0);
  for (int i = 0; i < 2; ++i) {
    for (const int cell : hidden) {
      mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell)] = 1;
      mask[static_cast<std::size_t>(i * testing::kCorridorStates + 2 * cell + 1)] = 1;
    }
  }
  const Learned l = LearnJoint(world, *set, mask, JointSampler::kBlocked, {}, 2);
  EXPECT_EQ(l.status, Status::kOk);
}


/// Counts, start distributions, log-likelihood and equilibrium posterior of two E-steps, to
/// rounding.
void ExpectSamePosterior(const EStepResult& a, const EStepResult& b, const char* what) {
  ASSERT_EQ(a.status, Status::kOk) << what;
  ASSERT_EQ(b.status, Status::kOk) << what;
  const double counts = MaxDifference(a.counts, b.counts);
  const double start = MaxDifference(a.start, b.start);
  const double posterior = MaxDifference(a.posterior, b.posterior);
  const double likelihood = std::abs(a.summary.log_likelihood - b.summary.log_likelihood);
  std::printf("%s: log Pr(Y) %.10f against %.10f; largest differences: counts %.2e, start %.2e, posterior %.2e\n", what,
              a.summary.log_likelihood, b.summary.log_likelihood, counts, start, posterior);
  EXPECT_LT(counts, 1e-9) << what;
  EXPECT_LT(start, 1e-9) << what;
  EXPECT_LT(posterior, 1e-9) << what;
  EXPECT_LT(likelihood, 1e-9 * (1.0 + std::abs(b.summary.log_likelihood))) << what;
}

TEST(MultiAgentEStep, ForwardBackwardIsTheEnumerationsPosterior) {
  // Eqs. 6.12 and 6.13 against the completions listed one by one, on logs shaped like a user's:
  // soft experts, an interaction while hidden, a log that starts mid-way (hidden first state),
  // parts of unequal length, episodes that end in a terminal state, the equilibrium given or
  // learned among the five.
  const std::vector<std::uint8_t> mask = HiddenStates(6, 10);
  const std::array<int, 2> hidden{3, 4};
  for (const int terminal : {-1, 7}) {
    CorridorWorld world(2, testing::kSuccess, terminal);
    ASSERT_TRUE(world.ok);
    // The terminal state pays little, so experts of the full reward would avoid it: with it,
    // experts closer to random walkers.
    const auto policies = SoftExperts(world, terminal < 0 ? 0.3 : 0.05);
    ASSERT_EQ(policies.size(), 2u);
    // The first seed whose two 12-step joint trajectories have 2 or 3 and 2 to 4 hidden
    // agent-steps (the first gets one more below),
    // an interaction at a hidden step, and (with the terminal state) an episode that ended.
    auto set = std::make_unique<JointSet>();
    std::uint64_t seed = 0;
    for (bool found = false; !found;) {
      ASSERT_LT(++seed, 5000u);
      auto complete = std::make_unique<JointSet>();
      ASSERT_EQ(testing::SampleCorridor(world, kProfile, 2, 12, seed, {}, *complete), Status::kOk);
      std::vector<std::uint8_t> flags(static_cast<std::size_t>(complete->total_steps()), 0);
      ASSERT_EQ(MarkObservedInteractions(world.model(), *complete, flags), Status::kOk);
      ASSERT_EQ(testing::SampleCorridor(world, kProfile, 2, 12, seed, hidden, *set), Status::kOk);
      bool hidden_meeting = false, ended = terminal < 0;
      bool sizes_ok = true;
      std::size_t k = 0;
      for (std::int32_t j = 0; j < 2 && sizes_ok; ++j) {
        int count = 0;
        for (std::int32_t i = 0; i < 2; ++i) {
          const std::span<const Step> part = set->Trajectory(2 * j + i);
          ended = ended || part.size() < 12;
          for (const Step& x : part) {
            count += x.state_observed() ? 0 : 1;
            hidden_meeting = hidden_meeting || (!x.state_observed() && flags[k] != 0);
            ++k;
          }
        }
        sizes_ok = count >= 2 && count <= (j == 0 ? 3 : 4);
      }
      found = sizes_ok && hidden_meeting && ended;
    }
    // A log that starts mid-way: agent 0's first state hidden in the first joint trajectory;
    // agent 1's part of the second cut short by three steps; one observed state's action hidden.
    auto user = std::make_unique<JointSet>();
    for (std::int32_t k = 0; k < set->size(); ++k) {
      ASSERT_EQ(user->Begin(set->Agent(k)), Status::kOk);
      std::span<const Step> part = set->Trajectory(k);
      if (k == 3 && part.size() > 4) part = part.first(part.size() - 3);
      for (std::size_t t = 0; t < part.size(); ++t) {
        Step x = part[t];
        if (k == 0 && t == 0) x = Step{kHidden, kHidden};
        if (k == 2 && t == 1) x.action = kHidden;
        ASSERT_EQ(user->Append(x), Status::kOk);
      }
    }
    MultiHiddenDataEmOptions options;
    options.hidden_candidates = mask;
    // Agent 0's hidden first state may be any state its start distribution allows.
    std::vector<std::uint8_t> first_mask = mask;
    for (std::size_t st = 0; st < static_cast<std::size_t>(testing::kCorridorStates); ++st) {
      first_mask[st] = first_mask[st] != 0 || world.mdps[0].initial[st] > 0.0 ? 1 : 0;
    }
    options.hidden_candidates = first_mask;
    for (const int pass : {0, 1, 2}) {
      // The equilibrium given, learned, and given with a floor large enough to matter.
      const bool learned = pass == 1;
      options.action_floor = pass == 2 ? 0.05 : 1e-12;
      options.equilibria = learned ? std::span<const std::int32_t>(kEquilibria) : std::span<const std::int32_t>();
      options.e_step = JointEStep::kEnumeration;
      const EStepResult listed = RunEStep(world, *user, policies, options);
      options.e_step = JointEStep::kForwardBackward;
      const EStepResult smoothed = RunEStep(world, *user, policies, options);
      char what[96];
      std::snprintf(what, sizeof what, "seed %d, %s, equilibrium %s, action floor %g", static_cast<int>(seed),
                    terminal < 0 ? "no terminal state" : "terminal state 7", learned ? "learned" : "given",
                    options.action_floor);
      ExpectSamePosterior(smoothed, listed, what);
    }
  }
}

TEST(MultiAgentEStep, ForwardBackwardRefusesWithoutRoomAndOnImpossibleLogs) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto policies = SoftPolicies(world, 0.3);
  auto set = std::make_unique<JointSet>();
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 8, 3, std::array<int, 1>{4}, *set), Status::kOk);
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MultiHiddenDataEmCapacity c;
  c.agents = 2;
  c.horizon = 8;
  testing::ArenaBuffer buffer(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  auto w = std::make_unique<MultiHiddenDataEmWorkspace>();
  ASSERT_EQ(w->Create(buffer.arena, sizes, c), Status::kOk);
  MultiHiddenDataEmOptions options;
  options.equilibrium = kProfile;
  options.e_step = JointEStep::kForwardBackward;
  const std::array<std::span<const double>, 2> pi{policies[0], policies[1]};
  MultiHiddenDataEmSummary summary;
  // No codes in the capacity: the workspace has no room for the messages.
  EXPECT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *w, summary),
            Status::kCapacityExceeded);
  // A jump of two cells in one step cannot happen under T.
  auto jump = std::make_unique<JointSet>();
  for (std::int32_t k = 0; k < 2; ++k) {
    ASSERT_EQ(jump->Begin(k), Status::kOk);
    ASSERT_EQ(jump->Append(Step{k == 0 ? 2 : 12, 0}), Status::kOk);
    ASSERT_EQ(jump->Append(Step{k == 0 ? 6 : 12, 0}), Status::kOk);
  }
  c.joint_codes = JointChainCodes(2, testing::kCorridorStates, world.model().length);
  testing::ArenaBuffer room(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  ASSERT_EQ(w->Create(room.arena, sizes, c), Status::kOk);
  EXPECT_EQ(detail::JointExpectation(world.model(), world.mdps, *jump, pi, options, options.m_step, 0, *w, summary),
            Status::kNumericalFailure);
  // Too few codes for the model.
  c.joint_codes -= 1;
  testing::ArenaBuffer small(MultiHiddenDataEmWorkspace::Bytes(sizes, c));
  ASSERT_EQ(w->Create(small.arena, sizes, c), Status::kOk);
  EXPECT_EQ(detail::JointExpectation(world.model(), world.mdps, *set, pi, options, options.m_step, 0, *w, summary),
            Status::kCapacityExceeded);
  // A whole-part draw needs the other agents' parts complete, and its own storage.
  {
    JointPathWorkspace paths;
    testing::ArenaBuffer path_room(JointPathWorkspace::Bytes(2, testing::kCorridorStates, 3, world.model().length, 8));
    ASSERT_EQ(paths.Create(path_room.arena, 2, testing::kCorridorStates, 3, world.model().length, 8), Status::kOk);
    const InteractionModel model = world.model();
    const std::array<std::span<const Step>, 2> given{set->Trajectory(0), set->Trajectory(1)};
    JointForwardBackwardProblem problem;
    problem.model = &model;
    problem.mdps = world.mdps;
    problem.policies = pi;
    problem.profile = kProfile;
    problem.parts = given;
    std::vector<Step> out(given[0].size());
    Rng rng(1);
    bool hidden_other = false;
    for (const Step& x : given[1]) hidden_other = hidden_other || !x.state_observed();
    ASSERT_TRUE(hidden_other);  // cell 4 is hidden, and agent 1 passes it
    EXPECT_EQ(DrawAgentPath(problem, 0, paths, rng, out), Status::kInvalidArgument);
    std::vector<Step> wrong(out.size() + 1);
    EXPECT_EQ(DrawAgentPath(problem, 0, paths, rng, wrong), Status::kInvalidArgument);
    JointPathWorkspace none;
    EXPECT_EQ(DrawAgentPath(problem, 1, none, rng, out), Status::kInvalidArgument);
    // With the other agent complete: a part impossible given it fails, and leaves the index
    // clean for the next draw, which succeeds and keeps the observed steps.
    auto complete = std::make_unique<JointSet>();
    ASSERT_EQ(testing::SampleCorridor(world, kProfile, 1, 8, 3, {}, *complete), Status::kOk);
    std::vector<Step> impossible(set->Trajectory(0).begin(), set->Trajectory(0).end());
    impossible[1] = Step{impossible[0].state == 2 ? 12 : 2, impossible[1].action};  // a jump
    const std::array<std::span<const Step>, 2> bad{impossible, complete->Trajectory(1)};
    problem.parts = bad;
    EXPECT_EQ(DrawAgentPath(problem, 0, paths, rng, out), Status::kNumericalFailure);
    bool clean = true;
    for (const std::int32_t x : paths.index) clean = clean && x == -1;
    EXPECT_TRUE(clean);
    const std::array<std::span<const Step>, 2> good{set->Trajectory(0), complete->Trajectory(1)};
    problem.parts = good;
    ASSERT_EQ(DrawAgentPath(problem, 0, paths, rng, out), Status::kOk);
    for (std::size_t t = 0; t < out.size(); ++t) {
      if (good[0][t].state_observed()) {
        EXPECT_EQ(out[t].state, good[0][t].state) << t;
      }
    }
    for (const std::int32_t x : paths.index) clean = clean && x == -1;
    EXPECT_TRUE(clean);
    // Storage sized for another interaction length is refused.
    JointPathWorkspace other;
    testing::ArenaBuffer other_room(JointPathWorkspace::Bytes(2, testing::kCorridorStates, 3, 3, 8));
    ASSERT_EQ(other.Create(other_room.arena, 2, testing::kCorridorStates, 3, 3, 8), Status::kOk);
    EXPECT_EQ(DrawAgentPath(problem, 0, other, rng, out), Status::kCapacityExceeded);
  }
  EXPECT_EQ(JointChainCodes(2, 16, 2), std::size_t{16 * 16 * 3 * 3 * 2});
  EXPECT_EQ(JointChainCodes(3, 16, 2), std::size_t{16 * 16 * 16 * 27 * 8});
  EXPECT_EQ(JointChainCodes(8, 1 << 20, 3), 0u);  // beyond the limit
  EXPECT_EQ(JointChainCodes(1, 16, 2), 0u);
}

TEST(MultiAgentEStep, OnLongLogsWholePartDrawsReachTheExactCountsWhereBlockedGibbsStalls) {
  // Logs far beyond enumeration: three joint trajectories of 40 steps, cells 3 to 5 hidden (101
  // hidden agent-steps); the exact counts from the forward-backward. A chain that redraws one
  // agent-step at a time mixes slowly here, since a hidden stretch is pinned by its observed
  // ends and its neighbours. One whole-part Metropolis-Hastings proposal per agent and sweep
  // (agent_proposals) moves it where the agents do not interact while hidden; there, proposals
  // drawn without the interaction are mostly refused. Whole parts drawn exactly given the other
  // agent (kAgentPaths) move in both cases.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto policies = SoftExperts(world, 0.3);
  ASSERT_EQ(policies.size(), 2u);
  auto complete = std::make_unique<JointSet>();
  auto set = std::make_unique<JointSet>();
  const std::array<int, 3> hidden{3, 4, 5};
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 3, 40, 11, {}, *complete), Status::kOk);
  ASSERT_EQ(testing::SampleCorridor(world, kProfile, 3, 40, 11, hidden, *set), Status::kOk);
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(complete->total_steps()), 0);
  ASSERT_EQ(MarkObservedInteractions(world.model(), *complete, flags), Status::kOk);
  const std::vector<std::uint8_t> mask = HiddenStates(6, 12);
  int total_hidden = 0;
  int calm = -1;     // a joint trajectory with no interaction at a hidden step
  int tangled = -1;  // one with such a step
  std::size_t k = 0;
  for (int j = 0; j < 3; ++j) {
    // Each joint trajectory alone.
    auto one = std::make_unique<JointSet>();
    int hidden_steps = 0;
    bool hidden_interaction = false;
    for (std::int32_t i = 0; i < 2; ++i) {
      ASSERT_EQ(one->Begin(i), Status::kOk);
      for (const Step& x : set->Trajectory(2 * j + i)) {
        ASSERT_EQ(one->Append(x), Status::kOk);
        hidden_steps += x.state_observed() ? 0 : 1;
        hidden_interaction = hidden_interaction || (!x.state_observed() && flags[k] != 0);
        ++k;
      }
    }
    total_hidden += hidden_steps;
    MultiHiddenDataEmOptions options;
    options.hidden_candidates = mask;
    options.e_step = JointEStep::kForwardBackward;
    const EStepResult exact = RunEStep(world, *one, policies, options);
    ASSERT_EQ(exact.status, Status::kOk);
    options.e_step = JointEStep::kGibbs;
    options.gibbs.samples = 600;
    options.gibbs.chains = 2;
    options.gibbs.sampler = JointSampler::kBlocked;
    const EStepResult blocked = RunEStep(world, *one, policies, options);
    options.gibbs.agent_proposals = 1;
    const EStepResult proposed = RunEStep(world, *one, policies, options);
    options.gibbs.agent_proposals = 0;
    options.gibbs.sampler = JointSampler::kAgentPaths;
    const EStepResult paths = RunEStep(world, *one, policies, options);
    ASSERT_EQ(blocked.status, Status::kOk);
    ASSERT_EQ(proposed.status, Status::kOk);
    ASSERT_EQ(paths.status, Status::kOk);
    const double blocked_error = MaxDifference(blocked.counts, exact.counts);
    const double proposed_error = MaxDifference(proposed.counts, exact.counts);
    const double paths_error = MaxDifference(paths.counts, exact.counts);
    std::printf("joint trajectory %d: %d hidden agent-steps, %s; max difference to the exact counts: blocked Gibbs "
                "%.4f, with whole-part proposals %.4f (%lld of %lld accepted), whole parts drawn exactly %.4f\n",
                j, hidden_steps, hidden_interaction ? "an interaction while hidden" : "no interaction while hidden",
                blocked_error, proposed_error, static_cast<long long>(proposed.summary.accepted),
                static_cast<long long>(proposed.summary.proposals), paths_error);
    if (hidden_interaction && tangled < 0) {
      // The first with an interaction while hidden: the exact whole-part draws move, the
      // proposals and one-step blocks do not.
      tangled = j;
      EXPECT_LT(paths_error, 0.05);
      EXPECT_GT(blocked_error, 3.0 * paths_error);
      EXPECT_GT(proposed_error, 3.0 * paths_error);
      // Proposals drawn without the interaction are refused here (a move that accepted
      // everything would not be Metropolis-Hastings).
      EXPECT_LT(2 * proposed.summary.accepted, proposed.summary.proposals);
    }
    if (hidden_interaction || calm >= 0) continue;
    calm = j;
    EXPECT_EQ(proposed.summary.accepted, proposed.summary.proposals);  // nothing for the interaction to refuse
    EXPECT_LT(proposed_error, 0.05);
    EXPECT_GT(blocked_error, 5.0 * proposed_error);
    EXPECT_LT(paths_error, 0.05);
  }
  EXPECT_EQ(total_hidden, 101);
  EXPECT_GE(calm, 0) << "no joint trajectory without an interaction at a hidden step";
  EXPECT_GE(tangled, 0) << "no joint trajectory with an interaction at a hidden step";
}

}  // namespace
}  // namespace irl
