#pragma once
/// \file
/// Multi-agent Hidden Data EM (section 6.3 of Bogert's dissertation) with a known equilibrium,
/// or with the equilibrium learned among candidates (`MultiHiddenDataEmOptions::equilibria`; one
/// equilibrium for all the data, a latent variable of the E-step, beyond the dissertation):
/// the hidden states and actions of all agents of a joint demonstration set (the joint layout of
/// irl/multi/interaction.hpp) are completed under the interacting model, and each agent's
/// reward weights are then learned by the MaxEnt M-step from its expected feature counts.
///
/// The model of a complete joint trajectory X is the joint simulation's (interaction.hpp):
///   Pr(X) = prod_i [ mu0_i(s^i_0) prod_t Pr(a^i_t | s^i_t, status_t) T^i(s^i_t, a^i_t, s^i_{t+1} | status_t) ],
/// where status_t, which agents are interacting at step t and at which step of their strategy,
/// is a deterministic function of the joint states up to t (the interaction rule). Outside an
/// interaction Pr(a | s) is the agent's stationary soft-max policy and T^i its MDP's; during one
/// the action is the equilibrium strategy's (probability 1) and the move completes with
/// probability iota, else the agent stays (T^I and Pr(A^I | S^I, S^J) of section 6.3). As in
/// the single-agent E-steps a small floor is added to every action probability, so that no
/// completion the observations allow has probability 0; a mu0 term enters only for a hidden
/// first state (a log may start mid-way).
///
/// What each agent's M-step matches. At steps where the agent plays its policy the completed
/// (s, a) counts; at steps where it interacts, the action was the equilibrium's and says nothing
/// about its reward, so the step counts as the policy's own expectation at that state,
/// sum_a pi(a | s) phi(s, a), as a hidden action would.
///
/// E-steps (`JointEStep`):
///  - kEnumeration: every completion of every joint trajectory weighed by Pr(X); exact, and
///    exponential in the hidden nodes: the reference for tiny problems.
///  - kForwardBackward: the multi-agent forward-backward of Eqs. 6.12 and 6.13
///    (irl/multi/joint_forward_backward.hpp); exact, linear in the trajectory's length and
///    exponential in the agents (S^N (length + 1)^N 2^(N (N - 1) / 2) codes per step, sized by
///    MultiHiddenDataEmCapacity::joint_codes): the reference for small problems.
///  - kGibbs: a Markov chain over the completions (Monte-Carlo EM), started from each agent's
///    exact posterior draw under its own policy alone (forward filtering, backward sampling,
///    interactions left out), with the samplers of section 6.3 (`JointSampler`):
///      kGibbs          one node (a state or an action) at a time;
///      kBlocked        one agent's state and action at a step, agents alternating;
///      kAgentsBlocked  every agent's state and action at a step ("Multi-Agent Blocked Gibbs");
///      kMultiStepBlocked  `block_length` steps of one agent, agents alternating ("X Timestep
///                      Blocked Gibbs"): the block is drawn exactly, its candidates enumerated,
///                      which needs (candidate states x A)^block_length room (block_candidates)
///                      and is refused with kCapacityExceeded beyond it (the dissertation draws
///                      the block by forward-backward instead; not built here).
///      kAgentPaths     beyond the dissertation: one agent's whole part at a time, drawn exactly
///                      given the other agents' parts (DrawAgentPath of
///                      irl/multi/joint_forward_backward.hpp: the forward-backward with the
///                      others clamped, interactions included); needs
///                      MultiHiddenDataEmCapacity::interaction_length.
///    A node's conditional needs the interaction status of every later step its value can
///    change: the chain replays the rule from the node until the status is again the one it
///    had, so a draw costs the candidates times a few steps, not times the trajectory.
///    Every draw is integer-sampled (QuantiseLogWeights, SampleQuantised), so a chain is
///    bit-identical on every target.
///
/// The policy is the stationary one (soft value iteration to convergence, S x A per agent).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/e_step.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"
#include "irl/multi/joint_forward_backward.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/solvers/soft_value_iteration.hpp"

namespace irl {

enum class JointEStep : std::uint8_t { kEnumeration, kForwardBackward, kGibbs };
enum class JointSampler : std::uint8_t { kGibbs, kBlocked, kAgentsBlocked, kMultiStepBlocked, kAgentPaths };

struct JointGibbsOptions {
  JointSampler sampler = JointSampler::kBlocked;
  int block_length = 3;  ///< kMultiStepBlocked: steps per block
  int burn_in = 10;      ///< sweeps discarded at the start of each chain
  int samples = 50;      ///< sweeps kept per chain
  int chains = 1;        ///< independent chains per E-step, each from its own start
  std::uint64_t seed = 1;
  /// false keeps every chain at its start: a diagnostic that shows what the moves contribute.
  bool move = true;
  /// Beyond the dissertation: after each sweep's blocks, this many independence
  /// Metropolis-Hastings moves per agent, each proposing the agent's whole part afresh from its
  /// posterior under its own policy alone (the chain's start distribution) and accepting it with
  /// the joint model's ratio. 0 (the default) leaves the samplers as section 6.3 has them.
  int agent_proposals = 0;
  [[nodiscard]] Status Validate() const {
    return (block_length >= 1 && burn_in >= 0 && samples >= 1 && chains >= 1 && agent_proposals >= 0)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct MultiHiddenDataEmOptions {
  JointEStep e_step = JointEStep::kGibbs;
  JointGibbsOptions gibbs{};
  /// The M-step: each agent's MaxEnt program (its `policy` is taken as kStationary).
  MaxEntOptions m_step{};
  int max_iterations = 30;
  double weight_tolerance = 1e-3;  ///< stop when no weight moved more than this
  /// The strategy each agent plays at interactions (N entries), when it is known.
  std::span<const std::int32_t> equilibrium{};
  /// Beyond the dissertation (section 8.1's open question): when not empty, E candidate
  /// equilibria (E x N, e.g. every pure one of FindPureEquilibria) and the one in use is learned
  /// as a latent variable of the E-step: kEnumeration sums over it, kGibbs draws it after every
  /// sweep from Pr(e | X) (uniform prior); its posterior is reported. `equilibrium` is then unused.
  std::span<const std::int32_t> equilibria{};
  /// Optional N x S mask: where agent i can be when hidden. Empty: anywhere.
  std::span<const std::uint8_t> hidden_candidates{};
  double action_floor = 1e-12;
  std::uint64_t max_completions = 1'000'000;  ///< kEnumeration, per joint trajectory
  Deadline deadline{};
  ParallelExecutor executor{};  ///< the agents' M-steps

  MultiHiddenDataEmOptions() { m_step.policy = MaxEntPolicy::kStationary; }
  [[nodiscard]] Status Validate() const {
    IRL_RETURN_IF_ERROR(gibbs.Validate());
    IRL_RETURN_IF_ERROR(m_step.Validate());
    return (max_iterations >= 1 && weight_tolerance >= 0.0 && action_floor >= 0.0 && max_completions >= 1)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct MultiHiddenDataEmSummary {
  int iterations = 0;
  Termination termination = Termination::kIterationLimit;
  double log_likelihood = 0.0;  ///< kEnumeration, kForwardBackward: log Pr(Y) at the last E-step
  std::int64_t draws = 0;       ///< kGibbs: blocks drawn in all E-steps
  std::int64_t proposals = 0;   ///< kGibbs with agent_proposals: whole-part moves proposed
  std::int64_t accepted = 0;    ///< ... and accepted
  std::int32_t equilibrium = -1;  ///< with `equilibria`: the index of the largest posterior
};

struct MultiHiddenDataEmCapacity {
  std::int32_t agents = 2;
  int horizon = 0;          ///< longest part
  std::size_t block_candidates = 0;  ///< largest candidate set of a draw (e.g. (S A)^N for kAgentsBlocked)
  std::int32_t equilibria = 1;       ///< candidate equilibria when the equilibrium is learned
  std::size_t joint_trajectories = 1;  ///< joint trajectories whose chains are kept at once (all of the set)
  /// kForwardBackward: codes of the joint chain per step (JointChainCodes); 0 leaves it out.
  std::size_t joint_codes = 0;
  /// kAgentPaths: the interaction model's length, which sizes the paths' storage; 0 leaves it out.
  std::int32_t interaction_length = 0;
};

/// Steps per segment of the chain start's checkpointed forward pass: ceil(sqrt(horizon)).
[[nodiscard]] constexpr std::size_t StartSegment(std::size_t horizon) {
  std::size_t k = 1;
  while (k * k < horizon) ++k;
  return k;
}
/// Checkpointed messages of that pass: one per segment.
[[nodiscard]] constexpr std::size_t StartCheckpoints(std::size_t horizon) {
  const std::size_t k = StartSegment(horizon);
  return (horizon + k - 1) / k;
}

struct MultiHiddenDataEmWorkspace {
  MaxEntWorkspace maxent[kMaxAgents]{};
  DemonstrationStatistics stats[kMaxAgents]{};
  std::span<double> weights_before{};  ///< sum F
  std::span<Step> chain{};             ///< J * N * H: the current completion of each joint trajectory
  std::span<double> factor{};          ///< J * N * H: log factor of each agent's step
  std::span<std::int32_t> status{};    ///< J * N * H: interaction step of each agent's step, -1 when not
  std::span<JointState> entering{};    ///< J * (H + 1): the status entering each step
  std::span<double> log_weights{};     ///< block_candidates
  std::span<double> weights{};         ///< block_candidates (scratch of the draws)
  std::span<std::uint32_t> thresholds{};  ///< block_candidates
  /// The chain start's forward messages over states (DrawAgentStart): StartCheckpoints(H)
  /// checkpoints and a segment of StartSegment(H) steps, (2 sqrt(H)) S doubles instead of H S A.
  std::span<double> alpha{};
  std::span<double> alpha_totals{};    ///< H: each step's normaliser of the state-action weights
  std::span<Step> proposal{};          ///< H: an agent's part before a whole-part proposal
  /// N * S: agent i's candidate states for a hidden step, in order, from [i * S]; and how many
  std::span<std::int32_t> candidate_states{};
  std::size_t candidate_counts[kMaxAgents]{};
  std::span<std::int32_t> hidden_nodes{};  ///< 2 N H (kEnumeration)
  std::span<Status> task_status{};     ///< N
  std::span<double> posterior{};       ///< E: Pr(e | Y) at the last E-step (the equilibrium learned)
  std::span<double> equilibrium_log{};  ///< J * E: log Pr(Y_j | e) (scratch)
  JointForwardBackwardWorkspace forward_backward{};  ///< kForwardBackward, when capacity.joint_codes > 0
  JointPathWorkspace paths{};  ///< kAgentPaths, when capacity.interaction_length > 0
  MultiHiddenDataEmCapacity capacity{};

  /// The M-step is the stationary program, which matches from each agent's first states alone.
  static constexpr DemonstrationStatistics::Slices kStatisticsSlices = DemonstrationStatistics::Slices::kStartOnly;

  [[nodiscard]] static constexpr std::size_t Bytes(std::span<const MdpSizes> sizes, const MultiHiddenDataEmCapacity& c) {
    std::size_t total = 0;
    std::size_t features = 0;
    const auto n = static_cast<std::size_t>(c.agents);
    const auto h = static_cast<std::size_t>(c.horizon);
    for (const MdpSizes& z : sizes) {
      total += MaxEntWorkspace::Bytes(z, 1) + DemonstrationStatistics::Bytes(z, c.horizon, kStatisticsSlices);
      features += static_cast<std::size_t>(z.features);
    }
    const std::size_t rows = sizes.empty() ? 1 : sizes[0].rows();
    const std::size_t candidates = c.block_candidates > rows ? c.block_candidates : rows;
    const std::size_t j = c.joint_trajectories > 0 ? c.joint_trajectories : 1;
    return total + ArenaBytes<double>(features > 0 ? features : 1) + ArenaBytes<Step>(j * n * h) +
           ArenaBytes<double>(j * n * h) + ArenaBytes<std::int32_t>(j * n * h) + ArenaBytes<JointState>(j * (h + 1)) +
           2 * ArenaBytes<double>(candidates) + ArenaBytes<std::uint32_t>(candidates) +
           ArenaBytes<double>((StartCheckpoints(h) + StartSegment(h)) *
                              static_cast<std::size_t>(sizes.empty() ? 1 : sizes[0].states)) +
           ArenaBytes<double>(h) +
           ArenaBytes<Step>(h) + ArenaBytes<std::int32_t>(2 * n * h) + ArenaBytes<Status>(n) +
           ArenaBytes<std::int32_t>(n * static_cast<std::size_t>(sizes.empty() ? 1 : sizes[0].states)) +
           ArenaBytes<double>(static_cast<std::size_t>(c.equilibria > 0 ? c.equilibria : 1)) +
           ArenaBytes<double>(j * static_cast<std::size_t>(c.equilibria > 0 ? c.equilibria : 1)) +
           (c.joint_codes > 0 && !sizes.empty()
                ? JointForwardBackwardWorkspace::Bytes(c.agents, sizes[0].states, sizes[0].actions, c.joint_codes, c.horizon)
                : 0) +
           (c.interaction_length > 0 && !sizes.empty()
                ? JointPathWorkspace::Bytes(c.agents, sizes[0].states, sizes[0].actions, c.interaction_length, c.horizon)
                : 0);
  }
  [[nodiscard]] Status Create(Arena& arena, std::span<const MdpSizes> sizes, const MultiHiddenDataEmCapacity& c) {
    if (c.agents < 2 || c.agents > kMaxAgents || sizes.size() != static_cast<std::size_t>(c.agents) || c.horizon < 1) {
      return Status::kInvalidArgument;
    }
    std::size_t features = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (sizes[i].states != sizes[0].states || sizes[i].actions != sizes[0].actions) return Status::kInvalidArgument;
      IRL_RETURN_IF_ERROR(maxent[i].Create(arena, sizes[i], 1));  // the stationary M-step: one S x A policy
      IRL_RETURN_IF_ERROR(stats[i].Create(arena, sizes[i], c.horizon, kStatisticsSlices));
      features += static_cast<std::size_t>(sizes[i].features);
    }
    const auto n = static_cast<std::size_t>(c.agents);
    const auto h = static_cast<std::size_t>(c.horizon);
    const std::size_t rows = sizes[0].rows();
    const std::size_t candidates = c.block_candidates > rows ? c.block_candidates : rows;
    weights_before = arena.Allocate<double>(features > 0 ? features : 1);
    const std::size_t j = c.joint_trajectories > 0 ? c.joint_trajectories : 1;
    chain = arena.Allocate<Step>(j * n * h);
    factor = arena.Allocate<double>(j * n * h);
    status = arena.Allocate<std::int32_t>(j * n * h);
    entering = arena.Allocate<JointState>(j * (h + 1));
    log_weights = arena.Allocate<double>(candidates);
    weights = arena.Allocate<double>(candidates);
    thresholds = arena.Allocate<std::uint32_t>(candidates);
    alpha = arena.Allocate<double>((StartCheckpoints(h) + StartSegment(h)) * static_cast<std::size_t>(sizes[0].states));
    alpha_totals = arena.Allocate<double>(h);
    proposal = arena.Allocate<Step>(h);
    candidate_states = arena.Allocate<std::int32_t>(n * static_cast<std::size_t>(sizes[0].states));
    hidden_nodes = arena.Allocate<std::int32_t>(2 * n * h);
    task_status = arena.Allocate<Status>(n);
    posterior = arena.Allocate<double>(static_cast<std::size_t>(c.equilibria > 0 ? c.equilibria : 1));
    equilibrium_log = arena.Allocate<double>(j * static_cast<std::size_t>(c.equilibria > 0 ? c.equilibria : 1));
    if (c.joint_codes > 0) {
      IRL_RETURN_IF_ERROR(forward_backward.Create(arena, c.agents, sizes[0].states, sizes[0].actions, c.joint_codes, c.horizon));
    }
    if (c.interaction_length > 0) {
      IRL_RETURN_IF_ERROR(paths.Create(arena, c.agents, sizes[0].states, sizes[0].actions, c.interaction_length, c.horizon));
    }
    capacity = c;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
  /// Agent i's stationary policy (S x A) at the returned weights.
  [[nodiscard]] std::span<const double> policy(std::size_t i, std::size_t rows) const {
    return std::span<const double>(maxent[i].policy).first(rows);
  }
};

namespace detail {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// One joint trajectory's chain: the completion, the cached log factors and statuses, and the
/// replay of the interaction rule that keeps them consistent.
struct JointChain {
  const InteractionModel* model = nullptr;
  std::span<const MdpView> mdps{};
  std::span<const std::span<const double>> policies{};  ///< per agent, S x A
  std::span<const std::int32_t> profile{};
  MultiHiddenDataEmWorkspace* w = nullptr;
  std::size_t lengths[kMaxAgents]{};
  std::size_t horizon = 0;
  std::size_t width = 0;  ///< agents
  double floor = 0.0;
  std::size_t slot = 0;   ///< which joint trajectory's arrays

  [[nodiscard]] std::size_t Cell(std::size_t i, std::size_t t) const {
    const auto h = static_cast<std::size_t>(w->capacity.horizon);
    return (slot * static_cast<std::size_t>(w->capacity.agents) + i) * h + t;
  }
  [[nodiscard]] Step& X(std::size_t i, std::size_t t) const { return w->chain[Cell(i, t)]; }
  [[nodiscard]] double& Factor(std::size_t i, std::size_t t) const { return w->factor[Cell(i, t)]; }
  [[nodiscard]] std::int32_t& StatusAt(std::size_t i, std::size_t t) const { return w->status[Cell(i, t)]; }
  [[nodiscard]] JointState& Entering(std::size_t t) const {
    return w->entering[slot * (static_cast<std::size_t>(w->capacity.horizon) + 1) + t];
  }

  /// log Pr of agent i's step t given its interaction step k (-1: not interacting).
  [[nodiscard]] double StepFactor(std::size_t i, std::size_t t, int k, bool hidden_first) const {
    const MdpView& mdp = mdps[i];
    const Step x = X(i, t);
    double lp = 0.0;
    if (t == 0 && hidden_first) {
      const double p0 = mdp.initial[static_cast<std::size_t>(x.state)];
      if (!(p0 > 0.0)) return -kInfinity;
      lp += Log(p0);
    }
    const std::size_t row = mdp.Row(x.state, x.action);
    if (!mdp.IsApplicable(x.state, x.action)) return -kInfinity;
    double pa = 0.0;
    if (k >= 0) {
      pa = (x.action == model->Action(profile[i], k) ? 1.0 : 0.0) + floor;
    } else {
      pa = policies[i][row] + floor;
    }
    if (!(pa > 0.0)) return -kInfinity;
    lp += Log(pa);
    if (t + 1 < lengths[i]) {
      if (mdp.IsTerminal(x.state)) return -kInfinity;
      const std::int32_t next = X(i, t + 1).state;
      double pt = mdp.Transition(x.state, x.action, next);
      if (k >= 0) pt = model->completion * pt + (1.0 - model->completion) * (next == x.state ? 1.0 : 0.0);
      if (!(pt > 0.0)) return -kInfinity;
      lp += Log(pt);
    }
    return lp;
  }

  /// Runs step t of the rule from the status entering it (`x`, updated to the status entering
  /// t + 1) and returns the sum of the agents' step factors; writes each agent's factor and
  /// interaction step to `factors` / `steps` when given.
  double Step_(JointState& x, std::size_t t, std::span<const std::uint8_t> hidden_first, double* factors,
               std::int32_t* steps) const {
    for (std::size_t i = 0; i < width; ++i) {
      x.active[i] = t < lengths[i];
      if (x.active[i]) x.state[i] = X(i, t).state;
    }
    StartInteractions(*model, x);
    double total = 0.0;
    for (std::size_t i = 0; i < width; ++i) {
      if (!x.active[i]) {
        x.before[i] = kHidden;
        continue;
      }
      const int k = x.interaction_step[i];
      const double f = StepFactor(i, t, k, hidden_first[i] != 0);
      if (factors != nullptr) factors[i] = f;
      if (steps != nullptr) steps[i] = k;
      total += f;
      x.before[i] = x.state[i];
      if (k >= 0 && ++x.interaction_step[i] >= model->length) x.interaction_step[i] = -1;
    }
    return total;
  }

  [[nodiscard]] bool SameStatus(const JointState& a, const JointState& b) const {
    for (std::size_t i = 0; i < width; ++i) {
      if (a.before[i] != b.before[i] || a.interaction_step[i] != b.interaction_step[i]) return false;
      for (std::size_t j = i + 1; j < width; ++j) {
        if (a.engaged[i][j] != b.engaged[i][j]) return false;
      }
    }
    return true;
  }

  /// Replays steps from `from` (the chain's values already changed at steps >= from) until
  /// `at_least` has been replayed and the status entering the next step equals the cached one.
  /// Returns the new minus the old log probability of the replayed steps; with `commit`, stores
  /// the new factors, statuses and entering statuses.
  double Replay(std::size_t from, std::size_t at_least, std::span<const std::uint8_t> hidden_first, bool commit) const {
    JointState x = Entering(from);
    double delta = 0.0;
    double factors[kMaxAgents];
    std::int32_t steps[kMaxAgents];
    for (std::size_t t = from; t < horizon; ++t) {
      Step_(x, t, hidden_first, factors, steps);
      for (std::size_t i = 0; i < width; ++i) {
        if (t >= lengths[i]) continue;
        // The cached factors are finite (a chain holds a completion of positive probability),
        // so one impossible step makes the candidate impossible whatever follows.
        if (!commit && factors[i] == -kInfinity) return -kInfinity;
        delta += factors[i] - Factor(i, t);
        if (commit) {
          Factor(i, t) = factors[i];
          StatusAt(i, t) = steps[i];
        }
      }
      const bool settled = t >= at_least && SameStatus(x, Entering(t + 1));
      if (commit) Entering(t + 1) = x;
      if (settled) break;
    }
    return delta;
  }

  /// Computes every factor, status and entering status from scratch; returns log Pr(X).
  double Rebuild(std::span<const std::uint8_t> hidden_first) const {
    JointState x;
    for (std::size_t i = 0; i < width; ++i) {
      x.before[i] = kHidden;
      x.interaction_step[i] = -1;
    }
    Entering(0) = x;
    double total = 0.0;
    double factors[kMaxAgents];
    std::int32_t steps[kMaxAgents];
    for (std::size_t t = 0; t < horizon; ++t) {
      total += Step_(x, t, hidden_first, factors, steps);
      for (std::size_t i = 0; i < width; ++i) {
        if (t >= lengths[i]) continue;
        Factor(i, t) = factors[i];
        StatusAt(i, t) = steps[i];
      }
      Entering(t + 1) = x;
    }
    return total;
  }
};

/// Whether state s may complete a hidden step of agent i.
inline bool Candidate(std::span<const std::uint8_t> candidates, std::size_t states, std::size_t i, std::int32_t s) {
  return candidates.empty() || candidates[i * states + static_cast<std::size_t>(s)] != 0;
}

/// Draws an index from log weights (the first n of w.log_weights) with the integer sampler.
[[nodiscard]] inline Status DrawLogWeighted(MultiHiddenDataEmWorkspace& w, std::size_t n, Rng& rng, std::size_t* index) {
  IRL_RETURN_IF_ERROR(QuantiseLogWeights(w.log_weights.first(n), w.weights.first(n), w.thresholds.first(n)));
  *index = SampleQuantised(w.thresholds.first(n), rng);
  return Status::kOk;
}

/// Weight of staying put in the chain's start (DrawAgentStart): small, so that a start stays put
/// where its MDP would not only when the observations call for it.
inline constexpr double kStayWeight = 1e-6;
/// Start draws per joint trajectory before the E-step gives up (kNumericalFailure).
inline constexpr int kStartAttempts = 50;

/// A posterior draw of agent i's part under its own policy alone (interactions left out, but a
/// move allowed to fail with a small weight, as one may during an interaction), by forward
/// filtering and backward sampling, into the chain: the chain's start. The filter keeps
/// O(sqrt(H) S) messages and computes the forward pass twice (see below).
[[nodiscard]] inline Status DrawAgentStart(const JointChain& c, std::size_t i, std::span<const Step> part,
                                           std::span<const std::uint8_t> candidates, Rng& rng) {
  MultiHiddenDataEmWorkspace& w = *c.w;
  const MdpView& mdp = c.mdps[i];
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const std::size_t rows = mdp.sizes.rows();
  const std::size_t length = part.size();
  const std::span<const double> pi = c.policies[i];
  auto allowed = [&](std::size_t t, std::int32_t s, std::int32_t a) {
    const Step& y = part[t];
    if (y.state_observed() ? s != y.state : !Candidate(candidates, states, i, s)) return false;
    if (y.action_observed() && a != y.action) return false;
    if (!mdp.IsApplicable(s, a)) return false;
    return !(t + 1 < length && mdp.IsTerminal(s));
  };
  // The forward pass computes, per step t, the message over states m_t (S) and the normaliser
  // z_t of the state-action weights m_t(s) (pi(a | s) + floor) over the allowed pairs; a weight
  // alpha_t(s, a) = m_t(s) (pi(a | s) + floor) / z_t is recomputed from them when needed. It
  // keeps the message of every k-th step (k = StartSegment) and the backward pass recomputes a
  // segment's messages from its checkpoint, the same operations in the same order, so the draw
  // is the one that storing every alpha_t would give, in (2 sqrt(H)) S doubles.
  const std::size_t segment = StartSegment(static_cast<std::size_t>(w.capacity.horizon));
  const std::span<double> checkpoints = w.alpha.first(StartCheckpoints(static_cast<std::size_t>(w.capacity.horizon)) * states);
  const std::span<double> messages = w.alpha.subspan(checkpoints.size(), segment * states);
  auto message_at = [&](std::size_t t) { return messages.subspan((t % segment) * states, states); };
  auto alpha = [&](std::size_t t, std::size_t r) {
    const auto s = static_cast<std::int32_t>(r / actions);
    const auto a = static_cast<std::int32_t>(r % actions);
    const double v = allowed(t, s, a) ? message_at(t)[static_cast<std::size_t>(s)] * (pi[r] + c.floor) : 0.0;
    return v / w.alpha_totals[t];
  };
  // m_t from m_{t-1} (in the segment buffer) or from the start; then z_t.
  auto forward = [&](std::size_t t) {
    const std::span<double> message = message_at(t);
    if (t == 0) {
      for (std::size_t s = 0; s < states; ++s) message[s] = part[0].state_observed() ? 1.0 : mdp.initial[s];
    } else {
      for (double& m : message) m = 0.0;
      for (std::size_t r = 0; r < rows; ++r) {
        const double before = alpha(t - 1, r);
        if (before == 0.0) continue;
        const auto s = static_cast<std::int32_t>(r / actions);
        const auto a = static_cast<std::int32_t>(r % actions);
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          message[static_cast<std::size_t>(mdp.Next(s, a, k))] += before * mdp.Probability(s, a, k);
        }
        // A move during an interaction may fail and leave the agent where it is; the start
        // allows that with a small weight, so that it is taken only where the observations
        // need it.
        message[static_cast<std::size_t>(s)] += before * kStayWeight;
      }
    }
    double total = 0.0;
    for (std::size_t r = 0; r < rows; ++r) {
      const auto s = static_cast<std::int32_t>(r / actions);
      const auto a = static_cast<std::int32_t>(r % actions);
      total += allowed(t, s, a) ? message[static_cast<std::size_t>(s)] * (pi[r] + c.floor) : 0.0;
    }
    w.alpha_totals[t] = total;
    return total > 0.0;
  };
  if (length == 0) return Status::kOk;
  for (std::size_t t = 0; t < length; ++t) {
    if (!forward(t)) return Status::kNumericalFailure;  // the observations are impossible under T
    if (t % segment == 0) {
      const std::span<const double> m = message_at(t);
      for (std::size_t s = 0; s < states; ++s) checkpoints[(t / segment) * states + s] = m[s];
    }
  }
  const std::size_t last_segment = (length - 1) / segment;
  for (std::size_t g = last_segment + 1; g-- > 0;) {
    const std::size_t first = g * segment;
    const std::size_t end = first + segment < length ? first + segment : length;
    if (g != last_segment) {  // the buffer holds the last segment's messages; recompute this one's
      const std::span<double> m = message_at(first);
      for (std::size_t s = 0; s < states; ++s) m[s] = checkpoints[g * states + s];
      for (std::size_t t = first + 1; t < end; ++t) static_cast<void>(forward(t));
    }
    for (std::size_t t = end; t-- > first;) {
      for (std::size_t r = 0; r < rows; ++r) {
        double v = alpha(t, r);
        if (v != 0.0 && t + 1 < length) {
          const auto s = static_cast<std::int32_t>(r / actions);
          const std::int32_t next = c.X(i, t + 1).state;
          v *= mdp.Transition(s, static_cast<std::int32_t>(r % actions), next) + (next == s ? kStayWeight : 0.0);
        }
        w.weights[r] = v;
      }
      IRL_RETURN_IF_ERROR(QuantiseWeights(w.weights.first(rows), w.thresholds.first(rows)));
      const std::size_t r = SampleQuantised(w.thresholds.first(rows), rng);
      c.X(i, t) = Step{static_cast<std::int32_t>(r / actions), static_cast<std::int32_t>(r % actions)};
    }
  }
  return Status::kOk;
}

/// log of agent i's part in the chain under DrawAgentStart's model, up to its normaliser: the
/// start term of a hidden first state, pi(a | s) + floor, and T + kStayWeight for staying put.
inline double StartLogWeight(const JointChain& c, std::size_t i, std::span<const Step> part) {
  const MdpView& mdp = c.mdps[i];
  double lp = 0.0;
  for (std::size_t t = 0; t < c.lengths[i]; ++t) {
    const Step x = c.X(i, t);
    if (t == 0 && !part[0].state_observed()) lp += Log(mdp.initial[static_cast<std::size_t>(x.state)]);
    lp += Log(c.policies[i][mdp.Row(x.state, x.action)] + c.floor);
    if (t + 1 < c.lengths[i]) {
      const std::int32_t next = c.X(i, t + 1).state;
      lp += Log(mdp.Transition(x.state, x.action, next) + (next == x.state ? kStayWeight : 0.0));
    }
  }
  return lp;
}

/// An independence Metropolis-Hastings move (JointGibbsOptions::agent_proposals): agent i's
/// whole part is drawn afresh by DrawAgentStart and kept with probability
/// min(1, Pr(X') q(X) / (Pr(X) q(X'))), Pr the joint model, q the start's; otherwise the part
/// is put back. *accepted says which.
[[nodiscard]] inline Status ProposeAgentPart(const JointChain& c, std::size_t i, std::span<const Step> part,
                                             std::span<const std::uint8_t> candidates,
                                             std::span<const std::uint8_t> hidden_first, Rng& rng, bool* accepted) {
  MultiHiddenDataEmWorkspace& w = *c.w;
  const std::size_t length = c.lengths[i];
  for (std::size_t t = 0; t < length; ++t) w.proposal[t] = c.X(i, t);
  const double old_joint = c.Rebuild(hidden_first);
  const double old_start = StartLogWeight(c, i, part);
  IRL_RETURN_IF_ERROR(DrawAgentStart(c, i, part, candidates, rng));
  const double new_joint = c.Rebuild(hidden_first);
  const double new_start = StartLogWeight(c, i, part);
  const std::uint32_t u = rng.NextU32() >> 1;  // drawn every time, so the stream does not depend on the ratio
  bool keep = false;
  if (new_joint > -kInfinity) {
    if (old_joint == -kInfinity) {
      keep = true;
    } else {
      const double log_ratio = (new_joint - old_joint) - (new_start - old_start);
      keep = log_ratio >= 0.0 || u < BernoulliThreshold(Exp(log_ratio));
    }
  }
  if (!keep) {
    for (std::size_t t = 0; t < length; ++t) c.X(i, t) = w.proposal[t];
    c.Rebuild(hidden_first);
  }
  *accepted = keep;
  return Status::kOk;
}

/// One block: the hidden variables among `count` (agent, step) pairs drawn jointly from their
/// conditional given the rest of the chain. Candidates are enumerated in mixed radix; each is
/// weighed by replaying the interaction rule from the step before the block.
[[nodiscard]] inline Status DrawBlock(const JointChain& c, std::span<const std::size_t> agents,
                                      std::span<const std::size_t> steps, bool states_too, bool actions_too,
                                      std::span<const std::span<const Step>> parts, std::span<const std::uint8_t> hidden_first,
                                      Rng& rng) {
  MultiHiddenDataEmWorkspace& w = *c.w;
  const auto states = static_cast<std::size_t>(c.mdps[0].num_states());
  const auto actions = static_cast<std::size_t>(c.mdps[0].num_actions());
  // Which variables of the block vary, and their ranges.
  std::size_t radix[2 * kMaxAgents];
  bool is_state[2 * kMaxAgents];
  std::size_t owner[2 * kMaxAgents];
  std::size_t vars = 0;
  std::size_t first = c.horizon, last = 0;
  std::size_t total = 1;
  for (std::size_t b = 0; b < agents.size(); ++b) {
    const std::size_t i = agents[b], t = steps[b];
    if (t >= c.lengths[i]) continue;
    const Step& y = parts[i][t];
    first = t < first ? t : first;
    last = t > last ? t : last;
    if (states_too && !y.state_observed()) {
      const std::size_t choices = w.candidate_counts[i];
      if (choices == 0) return Status::kNumericalFailure;
      if (total > w.log_weights.size() / choices) return Status::kCapacityExceeded;
      radix[vars] = choices;
      is_state[vars] = true;
      owner[vars++] = b;
      total *= choices;
    }
    if (actions_too && !y.action_observed()) {
      if (total > w.log_weights.size() / actions) return Status::kCapacityExceeded;
      radix[vars] = actions;
      is_state[vars] = false;
      owner[vars++] = b;
      total *= actions;
    }
  }
  if (vars == 0) return Status::kOk;
  if (total > w.log_weights.size()) return Status::kCapacityExceeded;
  const std::size_t from = first > 0 ? first - 1 : 0;
  bool any_state = false;
  for (std::size_t v = 0; v < vars; ++v) any_state = any_state || is_state[v];
  const std::size_t at_least = any_state ? last + 1 : last;
  Step saved[kMaxAgents];
  for (std::size_t b = 0; b < agents.size(); ++b) {
    if (steps[b] < c.lengths[agents[b]]) saved[b] = c.X(agents[b], steps[b]);
  }
  auto set_candidate = [&](std::size_t m) {
    bool ok = true;
    for (std::size_t v = vars; v-- > 0;) {
      const std::size_t value = m % radix[v];
      m /= radix[v];
      const std::size_t b = owner[v];
      Step& x = c.X(agents[b], steps[b]);
      if (is_state[v]) {
        x.state = w.candidate_states[agents[b] * states + value];
      } else {
        x.action = static_cast<std::int32_t>(value);
      }
    }
    return ok;
  };
  // A candidate state the agent cannot enter from its previous step (not a successor of that
  // step's state-action, nor the state itself, which a failed move during an interaction keeps)
  // makes that step's factor 0 whatever the interaction status: its weight is 0 without a replay.
  bool step_before_fixed[2 * kMaxAgents];
  for (std::size_t v = 0; v < vars; ++v) {
    const std::size_t b = owner[v];
    bool fixed = is_state[v] && steps[b] > 0;
    for (std::size_t o = 0; o < agents.size() && fixed; ++o) {
      fixed = !(agents[o] == agents[b] && steps[o] + 1 == steps[b]);
    }
    step_before_fixed[v] = fixed;
  }
  auto reachable = [&]() {
    for (std::size_t v = 0; v < vars; ++v) {
      if (!step_before_fixed[v]) continue;
      const std::size_t b = owner[v];
      const std::size_t i = agents[b];
      const Step before = c.X(i, steps[b] - 1);
      const std::int32_t s = c.X(i, steps[b]).state;
      if (s != before.state && !(c.mdps[i].Transition(before.state, before.action, s) > 0.0)) return false;
    }
    return true;
  };
  for (std::size_t m = 0; m < total; ++m) {
    w.log_weights[m] =
        set_candidate(m) && reachable() ? c.Replay(from, at_least, hidden_first, false) : -kInfinity;
  }
  std::size_t chosen = 0;
  const Status drawn = DrawLogWeighted(w, total, rng, &chosen);
  if (drawn != Status::kOk) {
    for (std::size_t b = 0; b < agents.size(); ++b) {
      if (steps[b] < c.lengths[agents[b]]) c.X(agents[b], steps[b]) = saved[b];
    }
    return drawn;
  }
  set_candidate(chosen);
  c.Replay(from, at_least, hidden_first, true);
  return Status::kOk;
}

/// Adds one completed joint trajectory, with weight `weight`, to every agent's statistics
/// (see the file comment: interacting steps count as the policy's expectation).
inline void AccumulateChain(const JointChain& c, std::span<const std::span<const Step>> parts, double weight,
                            const MaxEntOptions& m_step) {
  MultiHiddenDataEmWorkspace& w = *c.w;
  for (std::size_t i = 0; i < c.width; ++i) {
    const MdpView& mdp = c.mdps[i];
    const auto actions = mdp.num_actions();
    EStepOutput out;
    out.stats = &w.stats[i];
    const std::size_t to_go = StepsToGo(mdp, parts[i], static_cast<std::size_t>(w.stats[i].horizon));
    const double discount = ModelDiscount(m_step, mdp);
    double step_weight = 1.0;
    for (std::size_t t = 0; t < c.lengths[i]; ++t) {
      const Step x = c.X(i, t);
      if (c.StatusAt(i, t) < 0) {
        AddMarginal(mdp, out, to_go, t, mdp.Row(x.state, x.action), weight, step_weight);
      } else {
        for (std::int32_t a = 0; a < actions; ++a) {
          const std::size_t row = mdp.Row(x.state, a);
          const double p = c.policies[i][row];
          if (p > 0.0 && mdp.IsApplicable(x.state, a)) AddMarginal(mdp, out, to_go, t, row, weight * p, step_weight);
        }
      }
      step_weight *= discount;
    }
  }
}

/// The joint E-step of the file comment into every agent's statistics.
[[nodiscard]] inline Status JointExpectation(const InteractionModel& model, std::span<const MdpView> mdps,
                                             const TrajectoryStorage& set,
                                             std::span<const std::span<const double>> policies,
                                             const MultiHiddenDataEmOptions& options, const MaxEntOptions& m_step,
                                             int iteration, MultiHiddenDataEmWorkspace& w,
                                             MultiHiddenDataEmSummary& sum) {
  const auto n = static_cast<std::size_t>(model.agents);
  const auto joint = static_cast<std::size_t>(set.size()) / n;
  const double share = 1.0 / static_cast<double>(joint);
  const auto states = static_cast<std::size_t>(mdps[0].num_states());
  for (std::size_t i = 0; i < n; ++i) {
    DemonstrationStatistics& st = w.stats[i];
    for (double& x : st.feature_counts) x = 0.0;
    for (double& x : st.start) x = 0.0;
    for (double& x : st.step_weights) x = 0.0;
    for (double& x : st.entry) x = 0.0;
    std::size_t longest = 0;
    st.used_steps = 0;
    for (std::size_t j = 0; j < joint; ++j) {
      const std::size_t length = set.Trajectory(static_cast<std::int32_t>(j * n + i)).size();
      longest = length > longest ? length : longest;
      st.used_steps += static_cast<int>(length);
      double weight = share;
      const double discount = ModelDiscount(m_step, mdps[i]);
      for (std::size_t t = 0; t < length; ++t) {
        st.step_weights[t] += weight;
        weight *= discount;
      }
    }
    st.horizon = static_cast<int>(longest);
    st.trajectories = static_cast<int>(joint);
  }
  sum.log_likelihood = 0.0;
  const bool learned = !options.equilibria.empty();
  const std::size_t profiles = learned ? options.equilibria.size() / n : 1;
  for (std::size_t e = 0; e < profiles; ++e) w.posterior[e] = 0.0;
  // Every joint trajectory's chain, in its own slot.
  std::span<const Step> parts[kMaxAgents];
  std::uint8_t hidden_first[kMaxAgents];
  auto make_chain = [&](std::size_t j, JointChain& c) {
    c.model = &model;
    c.mdps = mdps;
    c.policies = policies;
    c.profile = learned ? options.equilibria.first(n) : options.equilibrium;
    c.w = &w;
    c.width = n;
    c.floor = options.action_floor;
    c.slot = j;
    c.horizon = 0;
    for (std::size_t i = 0; i < n; ++i) {
      parts[i] = set.Trajectory(static_cast<std::int32_t>(j * n + i));
      c.lengths[i] = parts[i].size();
      c.horizon = parts[i].size() > c.horizon ? parts[i].size() : c.horizon;
      hidden_first[i] = !parts[i].empty() && !parts[i][0].state_observed() ? 1 : 0;
    }
  };
  const std::span<const std::span<const Step>> part_view(parts, n);
  const std::span<const std::uint8_t> first_view(hidden_first, n);
  std::size_t state_choices[kMaxAgents];  // candidate states of each agent's hidden steps
  for (std::size_t i = 0; i < n; ++i) {
    state_choices[i] = 0;
    for (std::size_t s = 0; s < states; ++s) {
      if (Candidate(options.hidden_candidates, states, i, static_cast<std::int32_t>(s))) {
        w.candidate_states[i * states + state_choices[i]++] = static_cast<std::int32_t>(s);
      }
    }
    w.candidate_counts[i] = state_choices[i];
  }
  auto add_log = [](double x, double y) {
    if (x == -kInfinity) return y;
    if (y == -kInfinity) return x;
    return x > y ? x + Log(1.0 + Exp(y - x)) : y + Log(1.0 + Exp(x - y));
  };

  // Pr(e | Y) proportional to prod_j Pr(Y_j | e) from w.equilibrium_log (J x E), and log Pr(Y)
  // under the uniform prior on e (the exact E-steps).
  auto equilibrium_posterior = [&]() {
    double largest = -kInfinity;
    for (std::size_t e = 0; e < profiles; ++e) {
      double total = 0.0;
      for (std::size_t j = 0; j < joint; ++j) total += w.equilibrium_log[j * profiles + e];
      w.log_weights[e] = total;
      largest = total > largest ? total : largest;
    }
    if (largest == -kInfinity) return Status::kNumericalFailure;
    double norm = 0.0;
    for (std::size_t e = 0; e < profiles; ++e) norm += Exp(w.log_weights[e] - largest);
    for (std::size_t e = 0; e < profiles; ++e) w.posterior[e] = Exp(w.log_weights[e] - largest) / norm;
    sum.log_likelihood = largest + Log(norm) - Log(static_cast<double>(profiles));
    return Status::kOk;
  };

  if (options.e_step == JointEStep::kForwardBackward) {
    // The exact posterior of each joint trajectory by the multi-agent forward-backward; with the
    // equilibrium learned, first log Pr(Y_j | e) for every (j, e), then the smoothing under each
    // e weighted by Pr(e | Y).
    if (w.capacity.joint_codes == 0) return Status::kCapacityExceeded;
    JointForwardBackwardProblem problem;
    problem.model = &model;
    problem.mdps = mdps;
    problem.policies = policies;
    problem.candidates = options.hidden_candidates;
    problem.floor = options.action_floor;
    problem.parts = part_view;
    auto nothing = [](std::size_t, std::size_t, std::span<const double>, std::span<const double>) {};
    auto accumulate = [&](double weight) {
      return [&, weight](std::size_t i, std::size_t t, std::span<const double> own, std::span<const double> engaged) {
        const MdpView& mdp = mdps[i];
        const auto actions = static_cast<std::size_t>(mdp.num_actions());
        EStepOutput out;
        out.stats = &w.stats[i];
        const std::size_t to_go = StepsToGo(mdp, parts[i], static_cast<std::size_t>(w.stats[i].horizon));
        double step_weight = 1.0;
        const double discount = ModelDiscount(m_step, mdp);
        for (std::size_t u = 0; u < t; ++u) step_weight *= discount;
        for (std::size_t s = 0; s < states; ++s) {
          for (std::size_t a = 0; a < actions; ++a) {
            const double m = own[s * actions + a];
            if (m != 0.0) AddMarginal(mdp, out, to_go, t, s * actions + a, weight * m, step_weight);
          }
          if (engaged[s] == 0.0) continue;
          for (std::size_t a = 0; a < actions; ++a) {
            const double pa = policies[i][s * actions + a];
            if (pa > 0.0 && mdp.IsApplicable(static_cast<std::int32_t>(s), static_cast<std::int32_t>(a))) {
              AddMarginal(mdp, out, to_go, t, s * actions + a, weight * engaged[s] * pa, step_weight);
            }
          }
        }
      };
    };
    for (std::size_t j = 0; j < joint; ++j) {
      JointChain c;
      make_chain(j, c);
      for (std::size_t e = 0; e < profiles; ++e) {
        problem.profile = learned ? options.equilibria.subspan(e * n, n) : options.equilibrium;
        double log_ye = 0.0;
        if (learned) {
          const Status s = JointForwardBackward(problem, w.forward_backward, &log_ye, nothing, false);
          if (s == Status::kNumericalFailure) {
            log_ye = -kInfinity;
          } else {
            IRL_RETURN_IF_ERROR(s);
          }
          w.equilibrium_log[j * profiles + e] = log_ye;
        } else {
          IRL_RETURN_IF_ERROR(JointForwardBackward(problem, w.forward_backward, &log_ye, accumulate(share)));
          sum.log_likelihood += log_ye;
        }
      }
    }
    if (!learned) {
      w.posterior[0] = 1.0;
      return Status::kOk;
    }
    IRL_RETURN_IF_ERROR(equilibrium_posterior());
    for (std::size_t j = 0; j < joint; ++j) {
      JointChain c;
      make_chain(j, c);
      for (std::size_t e = 0; e < profiles; ++e) {
        if (w.posterior[e] == 0.0 || w.equilibrium_log[j * profiles + e] == -kInfinity) continue;
        problem.profile = options.equilibria.subspan(e * n, n);
        double log_ye = 0.0;
        IRL_RETURN_IF_ERROR(JointForwardBackward(problem, w.forward_backward, &log_ye, accumulate(share * w.posterior[e])));
      }
    }
    return Status::kOk;
  }

  if (options.e_step == JointEStep::kEnumeration) {
    // Every completion of every joint trajectory; with the equilibrium learned, under each e,
    // and Pr(e | Y) proportional to prod_j Pr(Y_j | e) (one equilibrium for all the data).
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        // The posterior of e from the per-trajectory likelihoods of pass 0.
        IRL_RETURN_IF_ERROR(equilibrium_posterior());
      }
      for (std::size_t j = 0; j < joint; ++j) {
        JointChain c;
        make_chain(j, c);
        std::size_t vars = 0;
        std::uint64_t total = 1;
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t t = 0; t < c.lengths[i]; ++t) {
            c.X(i, t) = Step{parts[i][t].state_observed() ? parts[i][t].state : 0,
                             parts[i][t].action_observed() ? parts[i][t].action : 0};
            for (int kind = 0; kind < 2; ++kind) {
              const bool hidden = kind == 0 ? !parts[i][t].state_observed() : !parts[i][t].action_observed();
              if (!hidden) continue;
              w.hidden_nodes[vars++] = static_cast<std::int32_t>((i * static_cast<std::size_t>(w.capacity.horizon) + t) * 2 +
                                                                 static_cast<std::size_t>(kind));
              const std::size_t choices = kind == 0 ? state_choices[i] : static_cast<std::size_t>(mdps[i].num_actions());
              if (choices == 0) return Status::kNumericalFailure;
              const auto radix = static_cast<std::uint64_t>(choices);
              total = total > options.max_completions / radix ? options.max_completions + 1 : total * radix;
            }
          }
        }
        if (total > options.max_completions) return Status::kCapacityExceeded;
        auto set_completion = [&](std::uint64_t m) {
          for (std::size_t v = vars; v-- > 0;) {
            const auto code = static_cast<std::size_t>(w.hidden_nodes[v]);
            const std::size_t cell = code / 2;
            const std::size_t i = cell / static_cast<std::size_t>(w.capacity.horizon);
            const std::size_t t = cell % static_cast<std::size_t>(w.capacity.horizon);
            Step& x = c.X(i, t);
            if (code % 2 == 0) {
              x.state = w.candidate_states[i * states + static_cast<std::size_t>(m % state_choices[i])];
              m /= state_choices[i];
            } else {
              const auto actions = static_cast<std::uint64_t>(mdps[i].num_actions());
              x.action = static_cast<std::int32_t>(m % actions);
              m /= actions;
            }
          }
        };
        for (std::size_t e = 0; e < profiles; ++e) {
          if (learned) c.profile = options.equilibria.subspan(e * n, n);
          if (pass == 0) {
            double log_e = -kInfinity;
            for (std::uint64_t m = 0; m < total; ++m) {
              set_completion(m);
              log_e = add_log(log_e, c.Rebuild(first_view));
            }
            w.equilibrium_log[j * profiles + e] = log_e;
            continue;
          }
          const double log_ye = w.equilibrium_log[j * profiles + e];
          if (log_ye == -kInfinity || w.posterior[e] == 0.0) continue;
          for (std::uint64_t m = 0; m < total; ++m) {
            set_completion(m);
            const double lp = c.Rebuild(first_view);
            if (lp == -kInfinity) continue;
            AccumulateChain(c, part_view, share * w.posterior[e] * Exp(lp - log_ye), m_step);
          }
        }
      }
    }
    if (!learned) w.posterior[0] = 1.0;
    return Status::kOk;
  }

  const JointGibbsOptions& g = options.gibbs;
  const double weight = share / (static_cast<double>(g.chains) * static_cast<double>(g.samples));
  const double sweep_weight = 1.0 / (static_cast<double>(g.chains) * static_cast<double>(g.samples));
  for (int r = 0; r < g.chains; ++r) {
    Rng rng(g.seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(iteration) * 1000003ULL +
                                               static_cast<std::uint64_t>(r) + 1));
    std::size_t current = 0;
    if (learned) current = static_cast<std::size_t>(rng.UniformBelow(static_cast<std::uint32_t>(profiles)));
    const std::span<const std::int32_t> chosen_profile =
        learned ? options.equilibria.subspan(current * n, n) : options.equilibrium;
    for (std::size_t j = 0; j < joint; ++j) {
      JointChain c;
      make_chain(j, c);
      c.profile = chosen_profile;
      // A start that stays put where no interaction explains it has probability 0: draw again.
      bool feasible = false;
      for (int attempt = 0; attempt < kStartAttempts && !feasible; ++attempt) {
        for (std::size_t i = 0; i < n; ++i) {
          IRL_RETURN_IF_ERROR(DrawAgentStart(c, i, parts[i], options.hidden_candidates, rng));
        }
        feasible = c.Rebuild(first_view) > -kInfinity;
      }
      if (!feasible) return Status::kNumericalFailure;
    }
    std::size_t agents[kMaxAgents];
    std::size_t steps[kMaxAgents];
    for (int sweep = 0; sweep < g.burn_in + g.samples; ++sweep) {
      if (options.deadline.Expired()) return Status::kOk;  // the caller sees the deadline and stops
      for (std::size_t j = 0; j < joint && g.move; ++j) {
        JointChain c;
        make_chain(j, c);
        c.profile = learned ? options.equilibria.subspan(current * n, n) : options.equilibrium;
        if (g.sampler == JointSampler::kAgentPaths) {
          // Each agent's whole part given the others' current parts.
          std::span<const Step> given[kMaxAgents];
          for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t k = 0; k < n; ++k) {
              given[k] = k == i ? parts[k] : std::span<const Step>(&c.X(k, 0), c.lengths[k]);
            }
            JointForwardBackwardProblem problem;
            problem.model = &model;
            problem.mdps = mdps;
            problem.policies = policies;
            problem.profile = c.profile;
            problem.parts = std::span<const std::span<const Step>>(given, n);
            problem.candidates = options.hidden_candidates;
            problem.floor = options.action_floor;
            IRL_RETURN_IF_ERROR(DrawAgentPath(problem, i, w.paths, rng, std::span<Step>(&c.X(i, 0), c.lengths[i])));
            c.Rebuild(first_view);
            ++sum.draws;
          }
        }
        for (std::size_t t = 0; t < c.horizon && g.sampler != JointSampler::kAgentPaths; ++t) {
          if (g.sampler == JointSampler::kAgentsBlocked) {
            for (std::size_t i = 0; i < n; ++i) {
              agents[i] = i;
              steps[i] = t;
            }
            IRL_RETURN_IF_ERROR(DrawBlock(c, std::span<const std::size_t>(agents, n), std::span<const std::size_t>(steps, n),
                                          true, true, part_view, first_view, rng));
            ++sum.draws;
            continue;
          }
          for (std::size_t i = 0; i < n; ++i) {
            agents[0] = i;
            steps[0] = t;
            if (g.sampler == JointSampler::kMultiStepBlocked) {
              if (t % static_cast<std::size_t>(g.block_length) != 0) continue;
              std::size_t count = 0;
              for (std::size_t u = t; u < t + static_cast<std::size_t>(g.block_length) && u < c.lengths[i]; ++u) {
                agents[count] = i;
                steps[count++] = u;
              }
              if (count == 0) continue;
              IRL_RETURN_IF_ERROR(DrawBlock(c, std::span<const std::size_t>(agents, count),
                                            std::span<const std::size_t>(steps, count), true, true, part_view, first_view,
                                            rng));
            } else if (g.sampler == JointSampler::kBlocked) {
              IRL_RETURN_IF_ERROR(DrawBlock(c, std::span<const std::size_t>(agents, 1), std::span<const std::size_t>(steps, 1),
                                            true, true, part_view, first_view, rng));
            } else {
              IRL_RETURN_IF_ERROR(DrawBlock(c, std::span<const std::size_t>(agents, 1), std::span<const std::size_t>(steps, 1),
                                            true, false, part_view, first_view, rng));
              IRL_RETURN_IF_ERROR(DrawBlock(c, std::span<const std::size_t>(agents, 1), std::span<const std::size_t>(steps, 1),
                                            false, true, part_view, first_view, rng));
            }
            ++sum.draws;
          }
        }
        for (int q = 0; q < g.agent_proposals; ++q) {
          for (std::size_t i = 0; i < n; ++i) {
            bool accepted = false;
            IRL_RETURN_IF_ERROR(ProposeAgentPart(c, i, parts[i], options.hidden_candidates, first_view, rng, &accepted));
            ++sum.proposals;
            sum.accepted += accepted ? 1 : 0;
          }
        }
      }
      if (learned && g.move) {
        // The equilibrium in use given every completion: Pr(e | X) proportional to prod_j Pr(X_j | e).
        for (std::size_t e = 0; e < profiles; ++e) {
          double total = 0.0;
          for (std::size_t j = 0; j < joint; ++j) {
            JointChain c;
            make_chain(j, c);
            c.profile = options.equilibria.subspan(e * n, n);
            total += c.Rebuild(first_view);
          }
          w.equilibrium_log[e] = total;
        }
        for (std::size_t e = 0; e < profiles; ++e) w.log_weights[e] = w.equilibrium_log[e];
        IRL_RETURN_IF_ERROR(DrawLogWeighted(w, profiles, rng, &current));
        for (std::size_t j = 0; j < joint; ++j) {
          JointChain c;
          make_chain(j, c);
          c.profile = options.equilibria.subspan(current * n, n);
          c.Rebuild(first_view);
        }
      }
      if (sweep >= g.burn_in) {
        for (std::size_t j = 0; j < joint; ++j) {
          JointChain c;
          make_chain(j, c);
          c.profile = learned ? options.equilibria.subspan(current * n, n) : options.equilibrium;
          AccumulateChain(c, part_view, weight, m_step);
        }
        w.posterior[current] += sweep_weight;
      }
    }
  }
  return Status::kOk;
}

}  // namespace detail

/// Multi-agent Hidden Data EM with the equilibrium `options.equilibrium` known (section 6.3), or
/// with it learned among `options.equilibria` (w.posterior, summary->equilibrium):
/// from zero weights, E-step and per-agent MaxEnt M-steps in turn until no weight moves more
/// than weight_tolerance or max_iterations pass. `weights` holds every agent's weights, agent 0's
/// first. With a deadline the run returns kOk and Termination::kDeadline with the weights of the
/// last complete iteration, or, if it passed inside the M-steps, each agent's M-step's best point
/// so far. The deadline's clock is read from the M-step tasks, so with a parallel executor it
/// must be safe to read from several threads (the platform clock is). Fails with kInvalidOptions, kInvalidArgument (layout, sizes, the
/// equilibrium), kCapacityExceeded, kNumericalFailure (observations impossible under the model)
/// or an M-step's status.
[[nodiscard]] inline Status SolveMultiHiddenDataEm(const InteractionModel& model, std::span<const MdpView> mdps,
                                                   const TrajectoryStorage& set, const MultiHiddenDataEmOptions& options,
                                                   MultiHiddenDataEmWorkspace& w, std::span<double> weights,
                                                   MultiHiddenDataEmSummary* summary) {
  MultiHiddenDataEmSummary local;
  MultiHiddenDataEmSummary& sum = summary != nullptr ? *summary : local;
  sum = MultiHiddenDataEmSummary{};
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(ValidateInteraction(model, mdps));
  IRL_RETURN_IF_ERROR(ValidateJointLayout(set, model.agents));
  const auto n = static_cast<std::size_t>(model.agents);
  const bool learned = !options.equilibria.empty();
  if (set.size() == 0 || w.capacity.agents != model.agents || (!learned && options.equilibrium.size() != n) ||
      (learned && options.equilibria.size() % n != 0)) {
    return Status::kInvalidArgument;
  }
  if (static_cast<std::size_t>(set.size()) / n > w.capacity.joint_trajectories) return Status::kCapacityExceeded;
  if (learned && (options.equilibria.size() / n > static_cast<std::size_t>(w.capacity.equilibria) ||
                  options.equilibria.size() / n > w.log_weights.size())) {
    return Status::kCapacityExceeded;
  }
  if (options.gibbs.sampler == JointSampler::kMultiStepBlocked && options.gibbs.block_length > kMaxAgents) {
    return Status::kInvalidOptions;
  }
  if (options.e_step == JointEStep::kGibbs && options.gibbs.sampler == JointSampler::kAgentPaths &&
      w.capacity.interaction_length != model.length) {
    return Status::kCapacityExceeded;  // the paths' storage is sized for the model's interaction length
  }
  for (const std::int32_t k : learned ? options.equilibria : options.equilibrium) {
    if (k < 0 || k >= model.strategies()) return Status::kInvalidArgument;
  }
  const auto states = static_cast<std::size_t>(mdps[0].num_states());
  if (!options.hidden_candidates.empty() && options.hidden_candidates.size() != n * states) return Status::kInvalidArgument;
  std::size_t offsets[kMaxAgents + 1];
  detail::WeightOffsets(mdps, offsets);
  if (weights.size() != offsets[n]) return Status::kInvalidArgument;
  for (std::int32_t k = 0; k < set.size(); ++k) {
    const MdpView& mdp = mdps[static_cast<std::size_t>(set.Agent(k))];
    const std::span<const Step> steps = set.Trajectory(k);
    if (steps.empty() || steps.size() > static_cast<std::size_t>(w.capacity.horizon)) return Status::kCapacityExceeded;
    for (const Step& x : steps) {
      if (x.state_observed() && (x.state < 0 || x.state >= mdp.num_states())) return Status::kIndexOutOfRange;
      if (x.action_observed() && (x.action < 0 || x.action >= mdp.num_actions())) return Status::kIndexOutOfRange;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(mdps[i].discount < 1.0)) return Status::kInvalidArgument;  // the stationary policy
  }
  MaxEntOptions m_step = options.m_step;
  m_step.policy = MaxEntPolicy::kStationary;
  m_step.optimizer.deadline = options.deadline;
  m_step.lbfgs.deadline = options.deadline;
  const std::size_t rows = mdps[0].sizes.rows();
  std::span<const double> policies[kMaxAgents];
  for (std::size_t i = 0; i < n; ++i) policies[i] = w.maxent[i].policy.first(rows);
  auto refresh = [&](std::size_t i) {
    IRL_RETURN_IF_ERROR(ComputeReward(mdps[i], weights.subspan(offsets[i], offsets[i + 1] - offsets[i]), w.maxent[i].reward));
    SoftValueIterationOptions soft = m_step.stationary;
    soft.deadline = Deadline{};
    return SolveSoftValueIteration(mdps[i], w.maxent[i].reward, soft, w.maxent[i].soft, w.maxent[i].values,
                                   w.maxent[i].policy.first(rows), nullptr);
  };
  for (double& x : weights) x = 0.0;
  for (std::size_t i = 0; i < n; ++i) IRL_RETURN_IF_ERROR(refresh(i));
  sum.termination = Termination::kIterationLimit;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    IRL_RETURN_IF_ERROR(detail::JointExpectation(model, mdps, set, std::span<const std::span<const double>>(policies, n),
                                                 options, m_step, it, w, sum));
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    for (std::size_t f = 0; f < offsets[n]; ++f) w.weights_before[f] = weights[f];
    auto m_task = [&](std::int32_t agent) {
      const auto i = static_cast<std::size_t>(agent);
      Status s = SolveMaxEnt(mdps[i], w.stats[i], m_step, w.maxent[i],
                             weights.subspan(offsets[i], offsets[i + 1] - offsets[i]), nullptr);
      if (s == Status::kOk) s = refresh(i);
      w.task_status[i] = s;
    };
    options.executor.For(static_cast<std::int32_t>(n), m_task);
    for (std::size_t i = 0; i < n; ++i) IRL_RETURN_IF_ERROR(w.task_status[i]);
    ++sum.iterations;
    double moved = 0.0;
    for (std::size_t f = 0; f < offsets[n]; ++f) {
      const double d = Abs(weights[f] - w.weights_before[f]);
      moved = d > moved ? d : moved;
    }
    if (moved <= options.weight_tolerance) {
      sum.termination = Termination::kConverged;
      break;
    }
  }
  if (learned) {
    sum.equilibrium = 0;
    for (std::size_t e = 1; e < options.equilibria.size() / n; ++e) {
      if (w.posterior[e] > w.posterior[static_cast<std::size_t>(sum.equilibrium)]) sum.equilibrium = static_cast<std::int32_t>(e);
    }
  }
  return Status::kOk;
}

}  // namespace irl
