#pragma once
/// \file
/// IRL for several interacting experts watched under occlusion (chapter 6 of Bogert's
/// dissertation): mIRL*, mIRL*+ne and mIRL*+Int, the Q - V approach of section 6.2 applied to
/// each agent of a joint demonstration set (see irl/multi/interaction.hpp for the model and the
/// joint layout).
///
///  - mIRL* (section 6.1, Eqs. 6.1, 6.2): IRL* (irl/learning/irl_star.hpp) for each agent on its
///    own trajectories, its own MDP and its observed states; interactions are not modelled. The
///    agents are independent, so each has its own Nelder-Mead search.
///  - mIRL*+ne (section 6.1.1, Eqs. 6.3, 6.4): one Nelder-Mead search over all agents' weights.
///    At candidate weights every agent takes the optimal policy of its MDP; the visitation of the
///    agents' observed states comes from the joint projection (ProjectJoint: `rollouts` joint
///    episodes per joint trajectory, from its first states, as long as its parts), in which the
///    given equilibrium overrides the policies during interactions. The objective is
///      sqrt( sum_I (dL/dPr_I)^2 + sum_I sum_k (E_I[phi_k] - phi-hat_{k,I})^2 ),
///    dL/dPr_I the mean per joint trajectory of Q_I(s, a) - V_I(s) over agent I's observed steps
///    that are not seen to be interacting (MarkObservedInteractions: there the equilibrium, not
///    the policy, chose the action), E_I[phi] and phi-hat_I the projected and observed feature
///    counts per joint trajectory over agent I's observed states.
///  - mIRL*+Int (section 6.1.2, Eqs. 6.5, 6.6): as +ne with every equilibrium e of a set kept:
///    each is projected, weighted by
///      omega_e proportional to exp( - sum_I sum_{s in Obs_I(S)} |mu^e_I(s) - mu-hat_I(s)| )
///    with mu the visits per joint trajectory (projected and observed), and E_I[phi] is the
///    omega-weighted sum of the equilibria's projected counts. omega is recomputed at every
///    evaluation; after every iteration the omega of the best point so far is recorded with its
///    entropy (the trace of section 7.1.5).
///
/// The projections use common random numbers: equilibrium e's rollouts draw from a generator
/// seeded with (seed, e) afresh at each evaluation, and value iteration starts cold at every
/// evaluation (a warm start would break ties between equally good actions by the path taken),
/// so the objective is a deterministic function of the weights, as Nelder-Mead needs. The per-agent and per-equilibrium work of an evaluation
/// goes through `ParallelExecutor` (the host's thread pool; in sequence when none is given), and
/// every task writes only its own slot, so results are bit-identical however it is run.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/irl_star.hpp"
#include "irl/learning/optimizers.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"
#include "irl/solvers/policy_evaluation.hpp"
#include "irl/solvers/value_iteration.hpp"

namespace irl {

/// Runs independent tasks body(0) .. body(count - 1), possibly at once on several threads, and
/// returns when all have finished. With `run` unset they run in order on the caller's thread.
struct ParallelExecutor {
  void* context = nullptr;
  void (*run)(void* context, std::int32_t count, void* task, void (*body)(void* task, std::int32_t index)) = nullptr;

  template <class Body>
  void For(std::int32_t count, Body& body) const {
    if (run == nullptr || count <= 1) {
      for (std::int32_t i = 0; i < count; ++i) body(i);
      return;
    }
    run(context, count, &body, [](void* task, std::int32_t index) { (*static_cast<Body*>(task))(index); });
  }
};

/// How the interaction between the agents is treated.
enum class InteractionHandling : std::uint8_t {
  kIgnore,             ///< mIRL*: not modelled
  kKnownEquilibrium,   ///< mIRL*+ne: the one equilibrium given
  kWeighted,           ///< mIRL*+Int: every equilibrium given, weighted by omega
};

struct MirlStarOptions {
  InteractionHandling interaction = InteractionHandling::kWeighted;
  /// The search: per agent for kIgnore, over all agents' weights otherwise.
  NelderMeadOptions optimizer{};
  ValueIterationOptions value_iteration{};
  /// Joint episodes per joint trajectory in each projection.
  int rollouts = 16;
  std::uint64_t seed = 1;
  /// Profiles, E x N (one strategy per agent each): exactly one for kKnownEquilibrium, at least
  /// one for kWeighted (FindPureEquilibria gives them all); unused by kIgnore.
  std::span<const std::int32_t> equilibria{};
  /// Optional N x S mask: 1 where agent I's states are observed. When empty, Obs_I(S) is the set
  /// of states where agent I was seen with its action.
  std::span<const std::uint8_t> observed_states{};
  /// Runs the per-agent and per-equilibrium work; with kIgnore each agent's search reads
  /// `optimizer.deadline` on its task, so a deadline given with a parallel executor must be safe
  /// to read from several threads (the platform clock is).
  ParallelExecutor executor{};

  MirlStarOptions() {
    value_iteration.tolerance = 1e-9;
    value_iteration.sweep = ValueIterationSweep::kGaussSeidel;
    optimizer.max_evaluations = 1500;
  }
  [[nodiscard]] Status Validate() const {
    IRL_RETURN_IF_ERROR(value_iteration.Validate());
    IRL_RETURN_IF_ERROR(optimizer.Validate());
    return rollouts >= 1 ? Status::kOk : Status::kInvalidOptions;
  }
};

/// What a solve did besides its weights.
struct MirlStarSummary {
  OptimizerSummary optimizer{};  ///< the joint search; for kIgnore iterations and evaluations summed
  OptimizerSummary agents[kMaxAgents]{};  ///< kIgnore: each agent's search
  double objective = 0.0;        ///< at the returned weights (kIgnore: sum of the agents')
  std::int32_t equilibrium = -1;  ///< index of the largest omega (kWeighted), 0 (kKnownEquilibrium)
  std::int32_t trace_rows = 0;   ///< rows of the omega trace written
};

/// Sizes a MirlStarWorkspace needs.
struct MirlStarCapacity {
  std::int32_t agents = 2;
  std::int32_t equilibria = 1;
  std::size_t trajectories = 0;  ///< of the joint set, all agents' parts counted
  std::size_t steps = 0;         ///< of the joint set
  int horizon = 0;               ///< longest part
  std::int32_t trace_rows = 0;   ///< omega trace rows kept (iterations)
  /// Storage for kIgnore's per-agent IRL* searches: each agent's copy of its trajectories and
  /// its per-step visitation and demonstration statistics (horizon x S doubles each). The joint
  /// methods (kKnownEquilibrium, kWeighted) use none of it; false sizes those for one step and
  /// no trajectory, which on the 124-state patrol with two 90-step parts saves 357,472 bytes,
  /// and SolveMirlStar then refuses kIgnore with kCapacityExceeded. Results are the same either way.
  bool per_agent_searches = true;
};

struct MirlStarWorkspace {
  IrlStarWorkspace agent[kMaxAgents]{};
  ArenaTrajectories part[kMaxAgents]{};
  SamplingWorkspace sampler[kMaxAgents]{};
  std::span<double> counts{};            ///< E * N * S * A: projected visits per equilibrium
  std::span<double> omega{};             ///< E, at the last evaluation
  std::span<double> best_omega{};        ///< E, at the best point so far
  std::span<double> observed_counts{};   ///< N * F: phi-hat per joint trajectory
  std::span<double> observed_visits{};   ///< N * S: mu-hat per joint trajectory
  std::span<double> qv{};                ///< N
  std::span<std::uint8_t> interacting{};  ///< steps of the joint set
  std::span<Status> status{};            ///< max(N, E)
  std::span<double> omega_trace{};       ///< trace_rows * E: best omega after each iteration
  std::span<double> entropy_trace{};     ///< trace_rows
  NelderMeadWorkspace search{};
  MirlStarCapacity capacity{};

  [[nodiscard]] static constexpr std::size_t Bytes(std::span<const MdpSizes> sizes, const MirlStarCapacity& c) {
    std::size_t total = 0;
    std::int32_t features = 0;
    const auto e = static_cast<std::size_t>(c.equilibria > 0 ? c.equilibria : 1);
    const auto n = static_cast<std::size_t>(c.agents);
    for (const MdpSizes& z : sizes) {
      total += c.per_agent_searches
                   ? IrlStarWorkspace::Bytes(z, c.horizon) + ArenaTrajectories::Bytes(c.trajectories, c.steps)
                   : IrlStarWorkspace::Bytes(z, 1) + ArenaTrajectories::Bytes(0, 0);
      total += SamplingWorkspace::Bytes(z);
      features += z.features;
    }
    const std::size_t rows = sizes.empty() ? 0 : sizes[0].rows();
    const std::size_t states = sizes.empty() ? 0 : static_cast<std::size_t>(sizes[0].states);
    const auto trace = static_cast<std::size_t>(c.trace_rows > 0 ? c.trace_rows : 1);
    return total + ArenaBytes<double>(e * n * rows) + 2 * ArenaBytes<double>(e) +
           ArenaBytes<double>(static_cast<std::size_t>(features > 0 ? features : 1)) + ArenaBytes<double>(n * states) +
           ArenaBytes<double>(n) + ArenaBytes<std::uint8_t>(c.steps > 0 ? c.steps : 1) +
           ArenaBytes<Status>(n > e ? n : e) + ArenaBytes<double>(trace * e) + ArenaBytes<double>(trace) +
           NelderMeadWorkspace::Bytes(features);
  }
  /// sizes: one per agent; all must share S and A.
  [[nodiscard]] Status Create(Arena& arena, std::span<const MdpSizes> sizes, const MirlStarCapacity& c) {
    if (c.agents < 2 || c.agents > kMaxAgents || sizes.size() != static_cast<std::size_t>(c.agents) ||
        c.equilibria < 1 || c.horizon < 1 || c.trace_rows < 0) {
      return Status::kInvalidArgument;
    }
    std::int32_t features = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (sizes[i].states != sizes[0].states || sizes[i].actions != sizes[0].actions) return Status::kInvalidArgument;
      IRL_RETURN_IF_ERROR(agent[i].Create(arena, sizes[i], c.per_agent_searches ? c.horizon : 1));
      IRL_RETURN_IF_ERROR(part[i].Create(arena, c.per_agent_searches ? c.trajectories : 0,
                                         c.per_agent_searches ? c.steps : 0));
      IRL_RETURN_IF_ERROR(sampler[i].Create(arena, sizes[i]));
      features += sizes[i].features;
    }
    const auto e = static_cast<std::size_t>(c.equilibria);
    const auto n = static_cast<std::size_t>(c.agents);
    counts = arena.Allocate<double>(e * n * sizes[0].rows());
    omega = arena.Allocate<double>(e);
    best_omega = arena.Allocate<double>(e);
    observed_counts = arena.Allocate<double>(static_cast<std::size_t>(features));
    observed_visits = arena.Allocate<double>(n * static_cast<std::size_t>(sizes[0].states));
    qv = arena.Allocate<double>(n);
    interacting = arena.Allocate<std::uint8_t>(c.steps > 0 ? c.steps : 1);
    status = arena.Allocate<Status>(n > e ? n : e);
    omega_trace = arena.Allocate<double>(static_cast<std::size_t>(c.trace_rows) * e);
    entropy_trace = arena.Allocate<double>(static_cast<std::size_t>(c.trace_rows));
    IRL_RETURN_IF_ERROR(search.Create(arena, features));
    capacity = c;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
  /// Agent i's optimal policy at the returned weights.
  [[nodiscard]] std::span<const std::int32_t> policy(std::size_t i) const { return agent[i].policy; }
};

/// The entropy -sum p log p of a distribution (0 log 0 = 0), in nats.
[[nodiscard]] inline double Entropy(std::span<const double> p) {
  double h = 0.0;
  for (const double x : p) {
    if (x > 0.0) h -= x * Log(x);
  }
  return h;
}

namespace detail {

/// Offsets of each agent's weights in the concatenated vector.
inline void WeightOffsets(std::span<const MdpView> mdps, std::size_t* offsets) {
  offsets[0] = 0;
  for (std::size_t i = 0; i < mdps.size(); ++i) {
    offsets[i + 1] = offsets[i] + static_cast<std::size_t>(mdps[i].num_features());
  }
}

/// Fills what the joint objective needs from the data: observed feature counts and visits per
/// joint trajectory, each agent's observed-state mask, and the steps seen to be interacting.
[[nodiscard]] inline Status PrepareJointStatistics(const InteractionModel& model, std::span<const MdpView> mdps,
                                                   const TrajectoryStorage& set, const MirlStarOptions& options,
                                                   MirlStarWorkspace& w) {
  const int n = model.agents;
  const auto states = static_cast<std::size_t>(mdps[0].num_states());
  std::size_t offsets[kMaxAgents + 1];
  WeightOffsets(mdps, offsets);
  IRL_RETURN_IF_ERROR(MarkObservedInteractions(model, set, w.interacting.first(static_cast<std::size_t>(set.total_steps()))));
  for (double& x : w.observed_counts) x = 0.0;
  for (double& x : w.observed_visits) x = 0.0;
  const double share = 1.0 / static_cast<double>(set.size() / n);
  for (int i = 0; i < n; ++i) {
    const std::span<std::uint8_t> observed = w.agent[i].observed;
    if (!options.observed_states.empty()) {
      for (std::size_t s = 0; s < states; ++s) observed[s] = options.observed_states[static_cast<std::size_t>(i) * states + s];
    } else {
      for (std::size_t s = 0; s < states; ++s) observed[s] = 0;
    }
  }
  for (std::int32_t k = 0; k < set.size(); ++k) {
    const auto i = static_cast<std::size_t>(set.Agent(k));
    const MdpView& mdp = mdps[i];
    const auto features = static_cast<std::size_t>(mdp.num_features());
    for (const Step& x : set.Trajectory(k)) {
      if (!x.state_observed()) continue;
      w.observed_visits[i * states + static_cast<std::size_t>(x.state)] += share;
      if (!x.action_observed()) continue;
      if (options.observed_states.empty()) w.agent[i].observed[static_cast<std::size_t>(x.state)] = 1;
      const std::size_t row = mdp.Row(x.state, x.action);
      for (std::size_t f = 0; f < features; ++f) {
        w.observed_counts[offsets[i] + f] += share * mdp.features[row * features + f];
      }
    }
  }
  return Status::kOk;
}

/// Agent i's part of an evaluation: reward, optimal policy, Q - V over its observed steps that
/// are not seen interacting, and its policy prepared for sampling.
[[nodiscard]] inline Status EvaluateAgent(const MdpView& mdp, const TrajectoryStorage& set, int agents,
                                          std::int32_t agent, const MirlStarOptions& options,
                                          std::span<const double> weights, MirlStarWorkspace& w) {
  IrlStarWorkspace& a = w.agent[agent];
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, a.reward));
  IRL_RETURN_IF_ERROR(SolveValueIteration(mdp, a.reward, options.value_iteration, a.value_iteration, a.values,
                                          a.policy, nullptr));
  IRL_RETURN_IF_ERROR(ComputeQValues(mdp, a.reward, a.values, a.q));
  double qv = 0.0;
  std::size_t k = 0;
  for (std::int32_t j = 0; j < set.size(); ++j) {
    const std::span<const Step> steps = set.Trajectory(j);
    if (set.Agent(j) != agent) {
      k += steps.size();
      continue;
    }
    for (const Step& x : steps) {
      const bool seen_interacting = w.interacting[k++] != 0;
      if (!x.state_observed() || !x.action_observed() || seen_interacting) continue;
      qv += a.q[mdp.Row(x.state, x.action)] - a.values[static_cast<std::size_t>(x.state)];
    }
  }
  w.qv[static_cast<std::size_t>(agent)] = qv / static_cast<double>(set.size() / agents);
  IRL_RETURN_IF_ERROR(DeterministicToStochastic(mdp, a.policy, a.stochastic));
  return PrepareSampling(mdp, a.stochastic, {}, w.sampler[agent]);
}

}  // namespace detail

/// The joint objective of mIRL*+ne / mIRL*+Int at `weights` (all agents' weights, agent 0's
/// first); leaves the policies and omega of `weights` in the workspace. Requires
/// detail::PrepareJointStatistics to have run (SolveMirlStar does so).
[[nodiscard]] inline Status EvaluateJointObjective(const InteractionModel& model, std::span<const MdpView> mdps,
                                                   const TrajectoryStorage& set, const MirlStarOptions& options,
                                                   std::int32_t equilibria, std::span<const double> weights,
                                                   MirlStarWorkspace& w, double* objective) {
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  const std::size_t rows = mdps[0].sizes.rows();
  const auto states = static_cast<std::size_t>(mdps[0].num_states());
  const auto actions = static_cast<std::size_t>(mdps[0].num_actions());
  std::size_t offsets[kMaxAgents + 1];
  detail::WeightOffsets(mdps, offsets);
  auto agent_task = [&](std::int32_t i) {
    const auto u = static_cast<std::size_t>(i);
    w.status[u] = detail::EvaluateAgent(mdps[u], set, n, i, options, weights.subspan(offsets[u], offsets[u + 1] - offsets[u]), w);
  };
  options.executor.For(n, agent_task);
  for (std::size_t i = 0; i < width; ++i) IRL_RETURN_IF_ERROR(w.status[i]);
  const SamplingWorkspace* samplers = w.sampler;
  auto equilibrium_task = [&](std::int32_t e) {
    const auto u = static_cast<std::size_t>(e);
    const JointAgents agents{mdps, std::span<const SamplingWorkspace>(samplers, width),
                             options.equilibria.subspan(u * width, width)};
    Rng rng(options.seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(e) + 1));
    w.status[u] = ProjectJoint(model, agents, set, options.rollouts, rng, w.counts.subspan(u * width * rows, width * rows));
  };
  options.executor.For(equilibria, equilibrium_task);
  const auto count = static_cast<std::size_t>(equilibria);
  for (std::size_t e = 0; e < count; ++e) IRL_RETURN_IF_ERROR(w.status[e]);
  // omega (Eq. 6.5), by the log-sum-exp rule: subtract the smallest distance first.
  double smallest = 0.0;
  for (std::size_t e = 0; e < count; ++e) {
    double distance = 0.0;
    for (std::size_t i = 0; i < width; ++i) {
      const std::span<const double> c = w.counts.subspan((e * width + i) * rows, rows);
      for (std::size_t s = 0; s < states; ++s) {
        if (w.agent[i].observed[s] == 0) continue;
        double visits = 0.0;
        for (std::size_t a = 0; a < actions; ++a) visits += c[s * actions + a];
        distance += Abs(visits - w.observed_visits[i * states + s]);
      }
    }
    w.omega[e] = distance;
    smallest = (e == 0 || distance < smallest) ? distance : smallest;
  }
  double norm = 0.0;
  for (std::size_t e = 0; e < count; ++e) {
    w.omega[e] = Exp(smallest - w.omega[e]);
    norm += w.omega[e];
  }
  for (std::size_t e = 0; e < count; ++e) w.omega[e] /= norm;
  double total = 0.0;
  for (std::size_t i = 0; i < width; ++i) {
    total += w.qv[i] * w.qv[i];
    const MdpView& mdp = mdps[i];
    const auto features = static_cast<std::size_t>(mdp.num_features());
    for (std::size_t f = 0; f < features; ++f) {
      double expected = 0.0;
      for (std::size_t e = 0; e < count; ++e) {
        const std::span<const double> c = w.counts.subspan((e * width + i) * rows, rows);
        double sum = 0.0;
        for (std::size_t s = 0; s < states; ++s) {
          if (w.agent[i].observed[s] == 0) continue;
          for (std::size_t a = 0; a < actions; ++a) {
            const double v = c[s * actions + a];
            if (v != 0.0) sum += v * mdp.features[(s * actions + a) * features + f];
          }
        }
        expected += w.omega[e] * sum;
      }
      const double d = expected - w.observed_counts[offsets[i] + f];
      total += d * d;
    }
  }
  *objective = Sqrt(total);
  return IsFinite(*objective) ? Status::kOk : Status::kNumericalFailure;
}

/// mIRL*, mIRL*+ne or mIRL*+Int (options.interaction) on a joint demonstration set. `weights`
/// holds every agent's weights, agent 0's first, and is the starting point on entry and the
/// answer on return; the policies are in w.policy(i). With kWeighted, w.best_omega holds the
/// equilibria's weights at the answer and w.omega_trace / w.entropy_trace one row per iteration
/// (up to the capacity's trace_rows). Fails with kInvalidOptions, kInvalidArgument (sizes, layout,
/// an equilibrium index out of range), kCapacityExceeded (also: kIgnore on a workspace created
/// without per_agent_searches) or a solver's status.
[[nodiscard]] inline Status SolveMirlStar(const InteractionModel& model, std::span<const MdpView> mdps,
                                          const TrajectoryStorage& set, const MirlStarOptions& options,
                                          MirlStarWorkspace& w, std::span<double> weights, MirlStarSummary* summary) {
  MirlStarSummary local;
  MirlStarSummary& sum = summary != nullptr ? *summary : local;
  sum = MirlStarSummary{};
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(ValidateInteraction(model, mdps));
  IRL_RETURN_IF_ERROR(ValidateJointLayout(set, model.agents));
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  if (set.size() == 0 || w.capacity.agents != n) return Status::kInvalidArgument;
  std::size_t offsets[kMaxAgents + 1];
  detail::WeightOffsets(mdps, offsets);
  if (weights.size() != offsets[width]) return Status::kInvalidArgument;
  const auto states = static_cast<std::size_t>(mdps[0].num_states());
  if (!options.observed_states.empty() && options.observed_states.size() != width * states) {
    return Status::kInvalidArgument;
  }
  if (static_cast<std::size_t>(set.size()) > w.capacity.trajectories ||
      static_cast<std::size_t>(set.total_steps()) > w.capacity.steps) {
    return Status::kCapacityExceeded;
  }
  for (std::int32_t k = 0; k < set.size(); ++k) {
    const MdpView& mdp = mdps[static_cast<std::size_t>(set.Agent(k))];
    const std::span<const Step> steps = set.Trajectory(k);
    if (steps.size() > static_cast<std::size_t>(w.capacity.horizon)) return Status::kCapacityExceeded;
    for (std::size_t t = 0; t < steps.size(); ++t) {
      const Step& x = steps[t];
      if (x.state_observed() && (x.state < 0 || x.state >= mdp.num_states())) return Status::kIndexOutOfRange;
      if (x.action_observed() && (x.action < 0 || x.action >= mdp.num_actions())) return Status::kIndexOutOfRange;
      if (x.state_observed() && x.action_observed() && !mdp.IsApplicable(x.state, x.action)) {
        return Status::kNotApplicable;
      }
      if (x.state_observed() && mdp.IsTerminal(x.state) && t + 1 < steps.size()) return Status::kAfterTerminal;
    }
  }

  if (options.interaction == InteractionHandling::kIgnore) {
    if (!w.capacity.per_agent_searches) return Status::kCapacityExceeded;
    auto agent_task = [&](std::int32_t i) {
      const auto u = static_cast<std::size_t>(i);
      IrlStarOptions o;
      o.optimizer = options.optimizer;
      o.value_iteration = options.value_iteration;
      if (!options.observed_states.empty()) o.observed_states = options.observed_states.subspan(u * states, states);
      Status s = CopyAgentTrajectories(set, i, w.part[u]);
      if (s == Status::kOk) {
        s = SolveIrlStar(mdps[u], w.part[u], o, w.agent[u], weights.subspan(offsets[u], offsets[u + 1] - offsets[u]),
                         &sum.agents[u]);
      }
      w.status[u] = s;
    };
    options.executor.For(n, agent_task);
    sum.optimizer.termination = Termination::kConverged;
    for (std::size_t i = 0; i < width; ++i) {
      IRL_RETURN_IF_ERROR(w.status[i]);
      sum.optimizer.iterations += sum.agents[i].iterations;
      sum.optimizer.evaluations += sum.agents[i].evaluations;
      sum.objective += sum.agents[i].best_value;
      if (sum.agents[i].termination != Termination::kConverged) sum.optimizer.termination = sum.agents[i].termination;
    }
    sum.optimizer.best_value = sum.objective;
    return Status::kOk;
  }

  const std::size_t profiles = options.equilibria.size() / width;
  if (profiles * width != options.equilibria.size() || profiles < 1 ||
      (options.interaction == InteractionHandling::kKnownEquilibrium && profiles != 1)) {
    return Status::kInvalidArgument;
  }
  if (profiles > static_cast<std::size_t>(w.capacity.equilibria)) return Status::kCapacityExceeded;
  for (const std::int32_t k : options.equilibria) {
    if (k < 0 || k >= model.strategies()) return Status::kInvalidArgument;
  }
  const auto equilibria = static_cast<std::int32_t>(profiles);
  IRL_RETURN_IF_ERROR(detail::PrepareJointStatistics(model, mdps, set, options, w));
  double best = 0.0;
  bool any = false;
  auto objective = [&](std::span<const double> x, double* value, std::span<double>) {
    IRL_RETURN_IF_ERROR(EvaluateJointObjective(model, mdps, set, options, equilibria, x, w, value));
    if (!any || *value < best) {
      any = true;
      best = *value;
      for (std::size_t e = 0; e < profiles; ++e) w.best_omega[e] = w.omega[e];
    }
    return Status::kOk;
  };
  auto record = [&](const OptimizerSummary&) {
    if (sum.trace_rows >= w.capacity.trace_rows) return;
    const auto row = static_cast<std::size_t>(sum.trace_rows);
    for (std::size_t e = 0; e < profiles; ++e) w.omega_trace[row * profiles + e] = w.best_omega[e];
    w.entropy_trace[row] = Entropy(w.best_omega.first(profiles));
    ++sum.trace_rows;
  };
  IRL_RETURN_IF_ERROR(MinimizeNelderMead(objective, options.optimizer, w.search, weights, &sum.optimizer, record));
  IRL_RETURN_IF_ERROR(EvaluateJointObjective(model, mdps, set, options, equilibria, weights, w, &sum.objective));
  for (std::size_t e = 0; e < profiles; ++e) w.best_omega[e] = w.omega[e];
  sum.equilibrium = 0;
  for (std::size_t e = 1; e < profiles; ++e) {
    if (w.best_omega[e] > w.best_omega[static_cast<std::size_t>(sum.equilibrium)]) sum.equilibrium = static_cast<std::int32_t>(e);
  }
  return Status::kOk;
}

}  // namespace irl
