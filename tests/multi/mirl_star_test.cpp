// mIRL*, mIRL*+ne and mIRL*+Int on the corridor.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cmath>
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

constexpr std::array<std::int32_t, 10> kEquilibria = {0, 0, 0, 1, 0, 2, 1, 0, 2, 0};

struct Solved {
  std::vector<double> weights;
  std::vector<std::vector<std::int32_t>> policy;
  std::vector<double> omega;
  std::vector<double> entropy;
  MirlStarSummary summary;
  std::vector<double> lba;
  Status status = Status::kOk;
};

Solved Solve(const CorridorWorld& world, const JointSet& set, InteractionHandling handling,
             std::span<const std::int32_t> equilibria, ParallelExecutor executor = {},
             bool per_agent_searches = true) {
  Solved out;
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MirlStarCapacity c;
  c.agents = 2;
  c.equilibria = 5;
  c.trajectories = static_cast<std::size_t>(set.size());
  c.steps = static_cast<std::size_t>(set.total_steps());
  c.horizon = 60;
  c.trace_rows = 200;
  c.per_agent_searches = per_agent_searches;
  testing::ArenaBuffer buffer(MirlStarWorkspace::Bytes(sizes, c));
  auto w = std::make_unique<MirlStarWorkspace>();
  out.status = w->Create(buffer.arena, sizes, c);
  if (out.status != Status::kOk) return out;
  MirlStarOptions options;
  options.interaction = handling;
  options.equilibria = equilibria;
  options.executor = executor;
  options.optimizer.max_iterations = 150;
  out.weights.assign(2 * testing::kCorridorFeatures, 0.0);
  out.status = SolveMirlStar(world.model(), world.mdps, set, options, *w, out.weights, &out.summary);
  if (out.status != Status::kOk) return out;
  const std::size_t e = equilibria.size() / 2;
  out.omega.assign(w->best_omega.begin(), w->best_omega.begin() + static_cast<std::ptrdiff_t>(e));
  out.entropy.assign(w->entropy_trace.begin(), w->entropy_trace.begin() + out.summary.trace_rows);
  const auto truth = testing::CorridorWeights();
  for (std::size_t i = 0; i < 2; ++i) {
    const std::span<const std::int32_t> p = w->policy(i);
    out.policy.emplace_back(p.begin(), p.end());
    testing::ArenaBuffer mb(MetricsWorkspace::Bytes(z.states, z.actions, PolicyEvaluationMethod::kDense));
    MetricsWorkspace mw;
    if (mw.Create(mb.arena, z.states, z.actions, PolicyEvaluationMethod::kDense) != Status::kOk) break;
    std::vector<double> reward(z.rows());
    LearningMetrics metrics;
    if (ComputeReward(world.mdps[i], truth, reward) != Status::kOk ||
        EvaluateLearnedPolicy(world.mdps[i], reward, out.policy.back(), mw, &metrics) != Status::kOk) {
      out.status = Status::kNumericalFailure;
      return out;
    }
    out.lba.push_back(metrics.lba);
  }
  return out;
}

// Joint demonstrations of the corridor with the equilibrium `g` of kEquilibria, the end cells
// 0 and 7 hidden.
std::unique_ptr<JointSet> Demonstrations(const CorridorWorld& world, std::int32_t g) {
  auto set = std::make_unique<JointSet>();
  const std::array<int, 2> hidden{0, 7};
  const std::span<const std::int32_t> truth(kEquilibria.data() + 2 * g, 2);
  if (testing::SampleCorridor(world, truth, 10, 40, 100 + static_cast<std::uint64_t>(g), hidden, *set) != Status::kOk) {
    set->Clear();
  }
  return set;
}

// The learners' value iteration sweeps Gauss-Seidel by default (the patrol map's decisions rely on
// it for their time), to the tolerance the Q - V objective needs.
TEST(MirlStarOptions, SolveTheirMdpsByGaussSeidelSweepsByDefault) {
  const MirlStarOptions options;
  EXPECT_EQ(options.value_iteration.sweep, ValueIterationSweep::kGaussSeidel);
  EXPECT_EQ(options.value_iteration.tolerance, 1e-9);
  EXPECT_EQ(ValueIterationOptions{}.sweep, ValueIterationSweep::kJacobi);
}

TEST(MirlStarInt, IdentifiesTheGeneratingEquilibrium) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  for (std::int32_t g = 0; g < 5; ++g) {
    const auto set = Demonstrations(world, g);
    ASSERT_EQ(set->size(), 20);
    const Solved in = Solve(world, *set, InteractionHandling::kWeighted, kEquilibria);
    ASSERT_EQ(in.status, Status::kOk);
    EXPECT_EQ(in.summary.equilibrium, g);
    EXPECT_GT(in.omega[static_cast<std::size_t>(g)], 0.5) << g;
    // The trace: one row per iteration, entropies between 0 and ln 5, the last one the answer's
    // or (when the last iteration improved nothing) the best point's, which is the answer.
    ASSERT_EQ(in.summary.trace_rows, in.summary.optimizer.iterations);
    for (const double h : in.entropy) {
      EXPECT_GE(h, 0.0);
      EXPECT_LE(h, std::log(5.0) + 1e-12);
    }
    EXPECT_NEAR(in.entropy.back(), Entropy(in.omega), 1e-12);
  }
}

TEST(MirlStarNe, ModellingTheInteractionBeatsIgnoringIt) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  double plain = 0.0, ne = 0.0;
  for (std::int32_t g = 0; g < 5; ++g) {
    const auto set = Demonstrations(world, g);
    const std::span<const std::int32_t> truth(kEquilibria.data() + 2 * g, 2);
    const Solved a = Solve(world, *set, InteractionHandling::kIgnore, {});
    const Solved b = Solve(world, *set, InteractionHandling::kKnownEquilibrium, truth);
    ASSERT_EQ(a.status, Status::kOk);
    ASSERT_EQ(b.status, Status::kOk);
    plain += (a.lba[0] + a.lba[1]) / 10.0;
    ne += (b.lba[0] + b.lba[1]) / 10.0;
  }
  // Measured: mean LBA 0.938 for mIRL*, 1.000 for mIRL*+ne.
  EXPECT_GE(ne, 0.99);
  EXPECT_LT(plain, ne - 0.03);
}

TEST(MirlStarInt, WithOneCandidateEquilibriumItIsMirlStarNe) {
  // Eq. 6.6 with a single equilibrium, weighted 1, is Eq. 6.4: the same objective at every point,
  // so the same search and the same weights, bit for bit. (On the patrol task mIRL*+Int learns
  // worse routes than mIRL*+ne; this shows the weighing code adds nothing of its own when the
  // choice is made for it, so the difference comes from the other candidates.)
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  for (const std::int32_t g : {0, 3}) {
    const auto set = Demonstrations(world, g);
    const std::span<const std::int32_t> truth(kEquilibria.data() + 2 * g, 2);
    const Solved ne = Solve(world, *set, InteractionHandling::kKnownEquilibrium, truth);
    const Solved one = Solve(world, *set, InteractionHandling::kWeighted, truth);
    ASSERT_EQ(ne.status, Status::kOk);
    ASSERT_EQ(one.status, Status::kOk);
    EXPECT_EQ(one.omega, (std::vector<double>{1.0}));
    EXPECT_EQ(one.weights, ne.weights) << g;
    EXPECT_EQ(one.summary.optimizer.evaluations, ne.summary.optimizer.evaluations) << g;
  }
}

// Runs the tasks in reverse order, as another schedule of threads might.
void Reversed(void*, std::int32_t count, void* task, void (*body)(void*, std::int32_t)) {
  for (std::int32_t i = count; i-- > 0;) body(task, i);
}

TEST(MirlStarInt, TheScheduleOfTheTasksDoesNotChangeTheAnswer) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto set = Demonstrations(world, 3);
  const Solved a = Solve(world, *set, InteractionHandling::kWeighted, kEquilibria);
  const Solved b = Solve(world, *set, InteractionHandling::kWeighted, kEquilibria, ParallelExecutor{nullptr, Reversed});
  ASSERT_EQ(a.status, Status::kOk);
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.entropy, b.entropy);
}

TEST(MirlStarInt, AWorkspaceWithoutPerAgentSearchesIsSmallerAndGivesTheSameAnswer) {
  // The joint methods never touch the per-agent IRL* storage (per-step visitation, statistics,
  // trajectory copies): leaving it out must shrink the workspace by those arrays and change no
  // bit of the answer; plain mIRL*, which needs it, is refused.
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const MdpSizes z = world.mdps[0].sizes;
  const std::array<MdpSizes, 2> sizes{z, z};
  MirlStarCapacity full;
  full.agents = 2;
  full.equilibria = 5;
  full.trajectories = 20;
  full.steps = 800;
  full.horizon = 60;
  MirlStarCapacity lean = full;
  lean.per_agent_searches = false;
  const std::size_t saved = MirlStarWorkspace::Bytes(sizes, full) - MirlStarWorkspace::Bytes(sizes, lean);
  const auto states = static_cast<std::size_t>(z.states);
  // Per agent: two horizon x S arrays (59 steps fewer each) and the 800-step trajectory copy.
  EXPECT_GE(saved, 2 * (2 * 59 * states * sizeof(double) + 800 * sizeof(Step)));

  const auto set = Demonstrations(world, 3);
  const std::span<const std::int32_t> truth(kEquilibria.data() + 6, 2);
  for (const InteractionHandling handling : {InteractionHandling::kWeighted, InteractionHandling::kKnownEquilibrium}) {
    const std::span<const std::int32_t> given =
        handling == InteractionHandling::kWeighted ? std::span<const std::int32_t>(kEquilibria) : truth;
    const Solved a = Solve(world, *set, handling, given);
    const Solved b = Solve(world, *set, handling, given, {}, false);
    ASSERT_EQ(a.status, Status::kOk);
    ASSERT_EQ(b.status, Status::kOk);
    EXPECT_EQ(a.weights, b.weights);
    EXPECT_EQ(a.omega, b.omega);
    EXPECT_EQ(a.summary.optimizer.evaluations, b.summary.optimizer.evaluations);
  }
  EXPECT_EQ(Solve(world, *set, InteractionHandling::kIgnore, {}, {}, false).status, Status::kCapacityExceeded);
  EXPECT_EQ(Solve(world, *set, InteractionHandling::kIgnore, {}).status, Status::kOk);
}

TEST(MirlStar, RefusesInputThatDoesNotFit) {
  CorridorWorld world;
  ASSERT_TRUE(world.ok);
  const auto set = Demonstrations(world, 0);
  EXPECT_EQ(Solve(world, *set, InteractionHandling::kKnownEquilibrium, kEquilibria).status, Status::kInvalidArgument);
  const std::array<std::int32_t, 2> out_of_range{0, 3};
  EXPECT_EQ(Solve(world, *set, InteractionHandling::kWeighted, out_of_range).status, Status::kInvalidArgument);
  JointSet broken;  // agent 1's part first: not the joint layout
  ASSERT_EQ(broken.Begin(1), Status::kOk);
  ASSERT_EQ(broken.Append(Step{2, 0}), Status::kOk);
  ASSERT_EQ(broken.Begin(0), Status::kOk);
  ASSERT_EQ(broken.Append(Step{2, 0}), Status::kOk);
  EXPECT_EQ(Solve(world, broken, InteractionHandling::kIgnore, {}).status, Status::kInvalidArgument);
}

}  // namespace
}  // namespace irl
