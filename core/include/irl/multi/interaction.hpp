#pragma once
/// \file
/// Sparse interactions between agents (chapter 6 of Bogert's dissertation): the interaction game
/// and its pure Nash equilibria (section 6.1.1, Table 6.1), the rule that starts an interaction,
/// the behaviour during one (section 6.3), joint trajectories, and the joint simulation that
/// samples multi-agent demonstrations and projects the agents' visitation (section 6.1.1).
///
/// The model. Every agent has its own MDP over the same states (same map; T and reward may
/// differ). `place[s]` says where an agent in state s is. Two agents start an interaction at
/// step t when, both active and neither already interacting, they are at the same place, or they
/// swapped places between t - 1 and t. An interaction lasts `length` steps; during it each agent
/// plays the actions of its equilibrium strategy in order (the last one repeated), and each move
/// completes with probability `completion` (iota): otherwise the agent stays where it is
/// (T^I of section 6.3). After an interaction a pair interacts again only once the start rule has
/// been false for it at some step (they must part first), so two agents that stay together are
/// not locked in interaction for ever; the dissertation leaves this case open.
///
/// The game. `payoffs` is a two-player game between strategies; with more agents every pair
/// plays it, the lower-numbered agent as the row player, and each agent's payoff is the sum over
/// its pairs (a polymatrix game). A profile gives one strategy per agent, used in all of its
/// interactions. FindPureEquilibria enumerates every profile and keeps those where no agent
/// gains by changing its own strategy alone (weak inequalities: ties are equilibria, as the bold
/// entries of Table 6.1 need).
///
/// Joint trajectories. A set of N-agent joint trajectories stores joint trajectory j as the
/// trajectories j N + i, i = 0 .. N - 1, with Agent(j N + i) == i; all start at step 0, so step t
/// of each is the same instant. An agent's part may be shorter than the others' (its episode
/// ended in a terminal state, or the log of it stopped).

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// Most agents any multi-agent function takes (pair state is kept in fixed arrays of this size).
inline constexpr int kMaxAgents = 8;
/// Most profiles FindPureEquilibria enumerates (strategies ^ agents).
inline constexpr std::int64_t kMaxProfiles = 1 << 20;

/// A two-player game between `strategies` strategies: payoffs[(i * n + j) * 2 + p] is player p's
/// payoff when the row player plays i and the column player plays j.
struct InteractionGame {
  std::int32_t strategies = 0;
  std::span<const double> payoffs{};

  [[nodiscard]] double Payoff(std::int32_t row, std::int32_t column, int player) const {
    return payoffs[(static_cast<std::size_t>(row) * static_cast<std::size_t>(strategies) +
                    static_cast<std::size_t>(column)) * 2 + static_cast<std::size_t>(player)];
  }
};

/// Agent p's payoff in the polymatrix game of `profile` (one strategy per agent).
[[nodiscard]] inline double ProfilePayoff(const InteractionGame& game, std::span<const std::int32_t> profile,
                                          std::size_t p) {
  double u = 0.0;
  for (std::size_t q = 0; q < profile.size(); ++q) {
    if (q == p) continue;
    u += p < q ? game.Payoff(profile[p], profile[q], 0) : game.Payoff(profile[q], profile[p], 1);
  }
  return u;
}

/// Every pure Nash equilibrium of the game played by `agents` agents, in lexicographic order of
/// the profiles (agent 0's strategy most significant): profile k is profiles[k * agents ...].
/// `*count` is the number found; if it exceeds profiles.size() / agents, the first ones are
/// written and kCapacityExceeded returned. Fails with kInvalidArgument for fewer than 2 or more
/// than kMaxAgents agents, no strategies, a payoff span of the wrong size or a non-finite payoff,
/// or more than kMaxProfiles profiles. O(n^N N^2 n).
[[nodiscard]] inline Status FindPureEquilibria(const InteractionGame& game, int agents,
                                               std::span<std::int32_t> profiles, std::int32_t* count) {
  *count = 0;
  const auto n = static_cast<std::int64_t>(game.strategies);
  if (agents < 2 || agents > kMaxAgents || n < 1 ||
      game.payoffs.size() != static_cast<std::size_t>(n * n * 2)) {
    return Status::kInvalidArgument;
  }
  for (const double u : game.payoffs) {
    if (!IsFinite(u)) return Status::kInvalidArgument;
  }
  std::int64_t total = 1;
  for (int i = 0; i < agents; ++i) {
    total *= n;
    if (total > kMaxProfiles) return Status::kInvalidArgument;
  }
  const auto width = static_cast<std::size_t>(agents);
  std::int32_t profile[kMaxAgents]{};
  const std::span<std::int32_t> x(profile, width);
  std::int32_t found = 0;
  for (std::int64_t k = 0; k < total; ++k) {
    std::int64_t rest = k;
    for (std::size_t i = width; i-- > 0;) {
      x[i] = static_cast<std::int32_t>(rest % n);
      rest /= n;
    }
    bool equilibrium = true;
    for (std::size_t p = 0; p < width && equilibrium; ++p) {
      const std::int32_t own = x[p];
      const double u = ProfilePayoff(game, x, p);
      for (std::int32_t s = 0; s < game.strategies && equilibrium; ++s) {
        if (s == own) continue;
        x[p] = s;
        // A deviation must gain more than rounding to break the equilibrium.
        if (ProfilePayoff(game, x, p) > u + 1e-12 * (1.0 + Abs(u))) equilibrium = false;
        x[p] = own;
      }
    }
    if (!equilibrium) continue;
    if (static_cast<std::size_t>(found + 1) * width <= profiles.size()) {
      for (std::size_t i = 0; i < width; ++i) profiles[static_cast<std::size_t>(found) * width + i] = x[i];
    }
    ++found;
  }
  *count = found;
  return static_cast<std::size_t>(found) * width <= profiles.size() ? Status::kOk : Status::kCapacityExceeded;
}

/// The interaction model of the file comment, as views on caller-owned data.
struct InteractionModel {
  std::int32_t agents = 2;
  std::span<const std::int32_t> place{};  ///< S: where an agent in state s is
  std::int32_t length = 3;                ///< steps an interaction lasts
  double completion = 0.33;               ///< iota: probability that a move during one completes
  /// Strategy k's actions are strategy_actions[strategy_offsets[k] .. strategy_offsets[k + 1]).
  std::span<const std::int32_t> strategy_offsets{};
  std::span<const std::int32_t> strategy_actions{};
  InteractionGame game{};

  [[nodiscard]] std::int32_t strategies() const {
    return strategy_offsets.empty() ? 0 : static_cast<std::int32_t>(strategy_offsets.size()) - 1;
  }
  /// The action of `strategy` at step `k` (0-based) of an interaction: its k-th, or its last.
  [[nodiscard]] std::int32_t Action(std::int32_t strategy, std::int32_t k) const {
    const std::int32_t begin = strategy_offsets[static_cast<std::size_t>(strategy)];
    const std::int32_t end = strategy_offsets[static_cast<std::size_t>(strategy) + 1];
    const std::int32_t i = begin + k < end ? begin + k : end - 1;
    return strategy_actions[static_cast<std::size_t>(i)];
  }
  /// Whether agents in states (a, b) now, (a_before, b_before) one step earlier, meet: same place,
  /// or swapped places. A before-state of kHidden means there was no step before.
  [[nodiscard]] bool Meet(std::int32_t a, std::int32_t b, std::int32_t a_before, std::int32_t b_before) const {
    const std::int32_t pa = place[static_cast<std::size_t>(a)];
    const std::int32_t pb = place[static_cast<std::size_t>(b)];
    if (pa == pb) return true;
    if (a_before == kHidden || b_before == kHidden) return false;
    return pa == place[static_cast<std::size_t>(b_before)] && pb == place[static_cast<std::size_t>(a_before)];
  }
};

/// What ValidateInteraction found wrong: the status and where (-1 where it does not apply).
struct InteractionDefect {
  Status status = Status::kOk;
  std::int32_t agent = -1;     ///< the MDP concerned
  std::int32_t strategy = -1;  ///< the strategy concerned
  std::int32_t state = -1;     ///< the state concerned (place, or where an action is not applicable)
};

/// Checks a model against the agents' MDPs (one per agent): 2 to kMaxAgents agents and as many
/// MDPs, each with place.size() states; places non-negative; length >= 1; completion in (0, 1];
/// at least one strategy, each with at least one action; payoffs sized strategies^2 * 2 and
/// finite; every strategy action in range for every MDP and applicable in each of its
/// non-terminal states (a terminal state ends the episode, so no interaction move happens there).
[[nodiscard]] inline Status ValidateInteraction(const InteractionModel& model, std::span<const MdpView> mdps,
                                                InteractionDefect* defect = nullptr) {
  InteractionDefect local;
  InteractionDefect& d = defect != nullptr ? *defect : local;
  d = InteractionDefect{};
  auto fail = [&d](Status s, std::int32_t agent, std::int32_t strategy, std::int32_t state) {
    d = InteractionDefect{s, agent, strategy, state};
    return s;
  };
  if (model.agents < 2 || model.agents > kMaxAgents || mdps.size() != static_cast<std::size_t>(model.agents)) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  if (model.length < 1 || !(model.completion > 0.0 && model.completion <= 1.0)) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  for (std::size_t s = 0; s < model.place.size(); ++s) {
    if (model.place[s] < 0) return fail(Status::kIndexOutOfRange, -1, -1, static_cast<std::int32_t>(s));
  }
  const std::int32_t n = model.strategies();
  if (n < 1 || model.game.strategies != n ||
      model.game.payoffs.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * 2) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  for (const double u : model.game.payoffs) {
    if (!IsFinite(u)) return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  if (model.strategy_offsets[0] != 0 ||
      static_cast<std::size_t>(model.strategy_offsets[static_cast<std::size_t>(n)]) != model.strategy_actions.size()) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  for (std::int32_t k = 0; k < n; ++k) {
    if (model.strategy_offsets[static_cast<std::size_t>(k) + 1] <= model.strategy_offsets[static_cast<std::size_t>(k)]) {
      return fail(Status::kInvalidArgument, -1, k, -1);
    }
  }
  for (std::size_t i = 0; i < mdps.size(); ++i) {
    const MdpView& mdp = mdps[i];
    const auto agent = static_cast<std::int32_t>(i);
    if (static_cast<std::size_t>(mdp.num_states()) != model.place.size()) {
      return fail(Status::kInvalidArgument, agent, -1, -1);
    }
    for (std::int32_t k = 0; k < n; ++k) {
      for (std::int32_t j = model.strategy_offsets[static_cast<std::size_t>(k)];
           j < model.strategy_offsets[static_cast<std::size_t>(k) + 1]; ++j) {
        const std::int32_t a = model.strategy_actions[static_cast<std::size_t>(j)];
        if (a < 0 || a >= mdp.num_actions()) return fail(Status::kIndexOutOfRange, agent, k, -1);
        for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
          if (!mdp.IsTerminal(s) && !mdp.IsApplicable(s, a)) return fail(Status::kNotApplicable, agent, k, s);
        }
      }
    }
  }
  return Status::kOk;
}

/// Checks the joint layout of the file comment: size a multiple of `agents` and trajectory
/// j N + i of agent i. Fills `trajectory` with the first offending index if given.
[[nodiscard]] inline Status ValidateJointLayout(const TrajectoryStorage& set, int agents,
                                                std::int32_t* trajectory = nullptr) {
  if (agents < 1 || agents > kMaxAgents || set.size() % agents != 0) return Status::kInvalidArgument;
  for (std::int32_t k = 0; k < set.size(); ++k) {
    if (set.Agent(k) != k % agents) {
      if (trajectory != nullptr) *trajectory = k;
      return Status::kInvalidArgument;
    }
  }
  return Status::kOk;
}

/// The threshold of a Bernoulli(p) draw on the integer sampler's scale: success iff
/// (rng.NextU32() >> 1) < threshold.
[[nodiscard]] inline std::uint32_t BernoulliThreshold(double p) {
  if (!(p > 0.0)) return 0;
  if (p >= 1.0) return kSamplerScale;
  return static_cast<std::uint32_t>(p * static_cast<double>(kSamplerScale) + 0.5);
}

/// The joint state of a simulation: each agent's state, the step of its interaction (-1 when
/// not interacting), and which pairs have interacted and not parted since.
struct JointState {
  std::int32_t state[kMaxAgents]{};
  std::int32_t before[kMaxAgents]{};  ///< state one step earlier, kHidden at step 0
  std::int32_t interaction_step[kMaxAgents]{};
  bool active[kMaxAgents]{};
  bool engaged[kMaxAgents][kMaxAgents]{};
};

/// The agents that interact at this step: starts interactions by the rule of the file comment
/// and updates which pairs are engaged. Agents in `state.interaction_step >= 0` afterwards play
/// their strategies. O(N^2).
inline void StartInteractions(const InteractionModel& model, JointState& x) {
  const int n = model.agents;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const bool meet = x.active[i] && x.active[j] && model.Meet(x.state[i], x.state[j], x.before[i], x.before[j]);
      if (!meet) {
        x.engaged[i][j] = false;
        continue;
      }
      if (x.engaged[i][j] || x.interaction_step[i] >= 0 || x.interaction_step[j] >= 0) continue;
      x.interaction_step[i] = 0;
      x.interaction_step[j] = 0;
      x.engaged[i][j] = true;
    }
  }
}

/// Per-agent inputs of a joint simulation.
struct JointAgents {
  std::span<const MdpView> mdps{};                ///< one per agent
  std::span<const SamplingWorkspace> samplers{};  ///< each agent's MDP and policy, prepared
  std::span<const std::int32_t> profile{};        ///< each agent's strategy
};

namespace detail {

/// Agent i's action at this step of a joint simulation: its strategy's while it interacts
/// (strategy `strategy`), else drawn from its policy. Draws nothing while interacting.
inline std::int32_t JointAgentAction(const InteractionModel& model, const MdpView& mdp, const SamplingWorkspace& sampler,
                                     std::int32_t strategy, const JointState& x, std::size_t i, Rng& rng) {
  return x.interaction_step[i] >= 0 ? model.Action(strategy, x.interaction_step[i])
                                    : SampleAction(mdp, sampler, x.state[i], rng);
}

/// Moves agent i after it took `action`: records where it was, then draws its next state, during
/// an interaction only when the completion draw (threshold `complete`, BernoulliThreshold of
/// iota) succeeds, and advances the interaction, which ends after `model.length` steps.
inline void MoveJointAgent(const InteractionModel& model, const MdpView& mdp, const SamplingWorkspace& sampler,
                           std::uint32_t complete, std::int32_t action, JointState& x, std::size_t i, Rng& rng) {
  const std::int32_t s = x.state[i];
  x.before[i] = s;
  if (x.interaction_step[i] >= 0) {
    if ((rng.NextU32() >> 1) < complete) x.state[i] = SampleNext(mdp, sampler, s, action, rng);
    if (++x.interaction_step[i] >= model.length) x.interaction_step[i] = -1;
  } else {
    x.state[i] = SampleNext(mdp, sampler, s, action, rng);
  }
}

}  // namespace detail

/// Runs one joint episode: agent i starts in start[i] (kHidden: drawn from its sampler's start
/// distribution) and takes at most steps[i] steps, ending early after a step in a terminal state.
/// At each step t the interactions are started, then for each agent in index order: its action is
/// its strategy's (interacting) or drawn from its policy; `visit(agent, t, step, interacting)` is
/// called; unless it has ended, its next state is drawn (during an interaction, first the
/// completion draw, and on failure it stays). The draws happen in that order, so a seed fixes the
/// episode on every target. O(max steps (N^2 + N (A + K))).
template <class Visit>
[[nodiscard]] Status SimulateJointEpisode(const InteractionModel& model, const JointAgents& agents,
                                          std::span<const std::int32_t> start, std::span<const std::int32_t> steps,
                                          Rng& rng, Visit&& visit) {
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  if (agents.mdps.size() != width || agents.samplers.size() != width || agents.profile.size() != width ||
      start.size() != width || steps.size() != width) {
    return Status::kInvalidArgument;
  }
  const std::uint32_t complete = BernoulliThreshold(model.completion);
  JointState x;
  std::int32_t horizon = 0;
  for (int i = 0; i < n; ++i) {
    const MdpView& mdp = agents.mdps[static_cast<std::size_t>(i)];
    const std::int32_t s0 = start[static_cast<std::size_t>(i)];
    if (s0 != kHidden && (s0 < 0 || s0 >= mdp.num_states())) return Status::kInvalidArgument;
    const std::int32_t k = agents.profile[static_cast<std::size_t>(i)];
    if (k < 0 || k >= model.strategies()) return Status::kInvalidArgument;
    x.state[i] = s0 != kHidden ? s0
                               : static_cast<std::int32_t>(SampleQuantised(
                                     agents.samplers[static_cast<std::size_t>(i)].initial.first(
                                         static_cast<std::size_t>(mdp.num_states())),
                                     rng));
    x.before[i] = kHidden;
    x.interaction_step[i] = -1;
    x.active[i] = steps[static_cast<std::size_t>(i)] > 0;
    if (steps[static_cast<std::size_t>(i)] > horizon) horizon = steps[static_cast<std::size_t>(i)];
  }
  for (std::int32_t t = 0; t < horizon; ++t) {
    StartInteractions(model, x);
    for (int i = 0; i < n; ++i) {
      if (!x.active[i]) continue;
      const auto u = static_cast<std::size_t>(i);
      const MdpView& mdp = agents.mdps[u];
      const SamplingWorkspace& sampler = agents.samplers[u];
      const std::int32_t s = x.state[i];
      const std::int32_t a = detail::JointAgentAction(model, mdp, sampler, agents.profile[u], x, u, rng);
      visit(i, t, Step{s, a}, x.interaction_step[i] >= 0);
      if (mdp.IsTerminal(s) || t + 1 >= steps[u]) {
        x.before[i] = s;
        x.active[i] = false;
        continue;
      }
      detail::MoveJointAgent(model, mdp, sampler, complete, a, x, u, rng);
    }
  }
  return Status::kOk;
}

/// Appends `count` joint trajectories of at most `length` steps per agent to `set` in the joint
/// layout, each agent starting from its sampler's start distribution. `scratch` holds N * length
/// steps. O(count length (N^2 + N (A + K))).
[[nodiscard]] inline Status SampleJointTrajectories(const InteractionModel& model, const JointAgents& agents,
                                                    int count, int length, Rng& rng, std::span<Step> scratch,
                                                    TrajectoryStorage& set) {
  const auto width = static_cast<std::size_t>(model.agents);
  if (count < 0 || length < 1 || model.agents < 2 || model.agents > kMaxAgents ||
      scratch.size() < width * static_cast<std::size_t>(length)) {
    return Status::kInvalidArgument;
  }
  std::int32_t start[kMaxAgents];
  std::int32_t steps[kMaxAgents];
  std::int32_t used[kMaxAgents];
  for (std::size_t i = 0; i < width; ++i) {
    start[i] = kHidden;
    steps[i] = length;
  }
  for (int j = 0; j < count; ++j) {
    for (std::size_t i = 0; i < width; ++i) used[i] = 0;
    IRL_RETURN_IF_ERROR(SimulateJointEpisode(
        model, agents, std::span<const std::int32_t>(start, width), std::span<const std::int32_t>(steps, width), rng,
        [&](int agent, std::int32_t t, Step step, bool) {
          scratch[static_cast<std::size_t>(agent) * static_cast<std::size_t>(length) + static_cast<std::size_t>(t)] = step;
          used[agent] = t + 1;
        }));
    for (std::size_t i = 0; i < width; ++i) {
      IRL_RETURN_IF_ERROR(set.Begin(static_cast<std::int32_t>(i)));
      for (std::int32_t t = 0; t < used[i]; ++t) {
        IRL_RETURN_IF_ERROR(set.Append(scratch[i * static_cast<std::size_t>(length) + static_cast<std::size_t>(t)]));
      }
    }
  }
  return Status::kOk;
}

/// Joint projection (section 6.1.1): for each joint trajectory of `set` (joint layout), runs
/// `rollouts` joint episodes from its agents' first states (a hidden first state is drawn from
/// the start distribution) for as many steps as each agent's part has, playing `profile` at
/// interactions, and writes counts[i * S A + s A + a]: the mean, over rollouts and joint
/// trajectories, of agent i's visits to (s, a). All agents share S and A. O(trajectories
/// rollouts length (N^2 + N (A + K))).
[[nodiscard]] inline Status ProjectJoint(const InteractionModel& model, const JointAgents& agents,
                                         const TrajectoryStorage& set, int rollouts, Rng& rng,
                                         std::span<double> counts) {
  const int n = model.agents;
  const auto width = static_cast<std::size_t>(n);
  IRL_RETURN_IF_ERROR(ValidateJointLayout(set, n));
  if (rollouts < 1 || set.size() == 0 || agents.mdps.size() != width) return Status::kInvalidArgument;
  const std::size_t rows = agents.mdps[0].sizes.rows();
  const auto actions = static_cast<std::size_t>(agents.mdps[0].num_actions());
  for (std::size_t i = 1; i < width; ++i) {
    if (agents.mdps[i].sizes.rows() != rows || static_cast<std::size_t>(agents.mdps[i].num_actions()) != actions) {
      return Status::kInvalidArgument;
    }
  }
  if (counts.size() != width * rows) return Status::kInvalidArgument;
  for (double& c : counts) c = 0.0;
  const std::int32_t joint = set.size() / n;
  const double share = 1.0 / (static_cast<double>(rollouts) * static_cast<double>(joint));
  std::int32_t start[kMaxAgents];
  std::int32_t steps[kMaxAgents];
  for (std::int32_t j = 0; j < joint; ++j) {
    for (std::size_t i = 0; i < width; ++i) {
      const std::span<const Step> part = set.Trajectory(j * n + static_cast<std::int32_t>(i));
      start[i] = part.empty() ? kHidden : part[0].state;
      steps[i] = static_cast<std::int32_t>(part.size());
    }
    for (int r = 0; r < rollouts; ++r) {
      IRL_RETURN_IF_ERROR(SimulateJointEpisode(
          model, agents, std::span<const std::int32_t>(start, width), std::span<const std::int32_t>(steps, width), rng,
          [&](int agent, std::int32_t, Step step, bool) {
            counts[static_cast<std::size_t>(agent) * rows + static_cast<std::size_t>(step.state) * actions +
                   static_cast<std::size_t>(step.action)] += share;
          }));
    }
  }
  return Status::kOk;
}

/// Marks the steps of `set` (joint layout) at which the rule of the file comment, applied to
/// the observed states, shows an interaction: flags[k] for the k-th step of the set in storage
/// order (trajectory by trajectory). An interaction that starts while an agent is hidden is not
/// seen, and its steps are not marked. flags.size() == set.total_steps(). O(steps N^2).
[[nodiscard]] inline Status MarkObservedInteractions(const InteractionModel& model, const TrajectoryStorage& set,
                                                     std::span<std::uint8_t> flags) {
  const int n = model.agents;
  IRL_RETURN_IF_ERROR(ValidateJointLayout(set, n));
  if (flags.size() != static_cast<std::size_t>(set.total_steps())) return Status::kInvalidArgument;
  for (auto& f : flags) f = 0;
  const std::int32_t joint = set.size() / n;
  std::size_t offset[kMaxAgents];
  std::size_t base = 0;  // storage index of the joint trajectory's first step
  for (std::int32_t j = 0; j < joint; ++j) {
    std::size_t horizon = 0;
    JointState x;
    for (int i = 0; i < n; ++i) {
      offset[i] = base;
      const std::size_t size = set.Trajectory(j * n + i).size();
      base += size;
      horizon = size > horizon ? size : horizon;
      x.interaction_step[i] = -1;
      x.before[i] = kHidden;
    }
    for (std::size_t t = 0; t < horizon; ++t) {
      for (int i = 0; i < n; ++i) {
        const std::span<const Step> part = set.Trajectory(j * n + i);
        x.active[i] = t < part.size() && part[t].state_observed();
        x.state[i] = x.active[i] ? part[t].state : 0;
      }
      StartInteractions(model, x);
      for (int i = 0; i < n; ++i) {
        const std::span<const Step> part = set.Trajectory(j * n + i);
        if (x.interaction_step[i] >= 0 && t < part.size()) {
          flags[offset[i] + t] = 1;
          if (++x.interaction_step[i] >= model.length) x.interaction_step[i] = -1;
        }
        x.before[i] = x.active[i] ? x.state[i] : kHidden;
      }
    }
  }
  return Status::kOk;
}

/// Where and how agent `agent` of a fully observed joint set (joint layout) interacted, weighted
/// by discount^t as the visitation of Eq. 6.3 is: rho[s], the share of the discounted visits to s
/// spent interacting, and sigma[s * A + a], the share of those interacting visits in which the
/// action was a (rows of zeros where the agent never interacted). Interactions are found by
/// MarkObservedInteractions; `flags` holds set.total_steps() entries of scratch. Fails with
/// kHiddenData on a hidden step of the agent. O(steps N^2).
[[nodiscard]] inline Status ObservedInteractionShares(const InteractionModel& model, const TrajectoryStorage& set,
                                                      std::int32_t agent, std::int32_t actions, double discount,
                                                      std::span<std::uint8_t> flags, std::span<double> rho,
                                                      std::span<double> sigma) {
  for (std::int32_t j = 0; j < set.size(); ++j) {
    for (const Step& x : set.Trajectory(j)) {
      if (x.state_observed() && (x.state < 0 || static_cast<std::size_t>(x.state) >= model.place.size())) {
        return Status::kIndexOutOfRange;
      }
    }
  }
  IRL_RETURN_IF_ERROR(MarkObservedInteractions(model, set, flags));
  const std::size_t states = rho.size();
  const auto width = static_cast<std::size_t>(actions);
  if (sigma.size() != states * width || !(discount >= 0.0 && discount <= 1.0)) return Status::kInvalidArgument;
  for (double& x : rho) x = 0.0;
  for (double& x : sigma) x = 0.0;
  // rho first holds the discounted visits, sigma the discounted interacting (s, a) counts.
  std::size_t k = 0;
  for (std::int32_t j = 0; j < set.size(); ++j) {
    const std::span<const Step> steps = set.Trajectory(j);
    if (set.Agent(j) != agent) {
      k += steps.size();
      continue;
    }
    double weight = 1.0;
    for (const Step& x : steps) {
      const bool interacting = flags[k++] != 0;
      if (!x.state_observed() || !x.action_observed()) return Status::kHiddenData;
      if (static_cast<std::size_t>(x.state) >= states || x.action >= actions) return Status::kIndexOutOfRange;
      rho[static_cast<std::size_t>(x.state)] += weight;
      if (interacting) sigma[static_cast<std::size_t>(x.state) * width + static_cast<std::size_t>(x.action)] += weight;
      weight *= discount;
    }
  }
  for (std::size_t s = 0; s < states; ++s) {
    double interacting = 0.0;
    for (std::size_t a = 0; a < width; ++a) interacting += sigma[s * width + a];
    if (interacting > 0.0) {
      for (std::size_t a = 0; a < width; ++a) sigma[s * width + a] /= interacting;
    }
    rho[s] = rho[s] > 0.0 ? interacting / rho[s] : 0.0;
  }
  return Status::kOk;
}

/// Eq. 6.3, the exact piecewise visitation without occlusion: the discounted state visitation
/// mu = start + discount P^T mu of an agent that, in state s, interacts with probability rho[s]
/// (then takes action a with probability sigma[s A + a], and its move completes with
/// probability `completion`, else it stays) and otherwise follows `policy` (S x A rows). A
/// terminal state passes nothing on. Solved by fixed-point sweeps until the largest change is at
/// most tolerance * (1 + max mu), at most max_sweeps of them; `scratch` holds S. Requires
/// discount < 1. Fails with kInvalidArgument on sizes, or kNumericalFailure when the sweeps do
/// not settle. O(sweeps S A K).
[[nodiscard]] inline Status InteractionVisitation(const MdpView& mdp, std::span<const double> policy,
                                                  std::span<const double> rho, std::span<const double> sigma,
                                                  double completion, std::span<const double> start, double tolerance,
                                                  int max_sweeps, std::span<double> mu, std::span<double> scratch) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  if (policy.size() != mdp.sizes.rows() || sigma.size() != mdp.sizes.rows() || rho.size() != states ||
      start.size() != states || mu.size() != states || scratch.size() != states || !(mdp.discount < 1.0) ||
      !(completion >= 0.0 && completion <= 1.0) || !(tolerance > 0.0) || max_sweeps < 1) {
    return Status::kInvalidArgument;
  }
  for (std::size_t s = 0; s < states; ++s) mu[s] = start[s];
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    for (std::size_t s = 0; s < states; ++s) scratch[s] = start[s];
    for (std::size_t s = 0; s < states; ++s) {
      const auto state = static_cast<std::int32_t>(s);
      if (mu[s] == 0.0 || mdp.IsTerminal(state)) continue;
      const double flow = mdp.discount * mu[s];
      for (std::size_t a = 0; a < actions; ++a) {
        const auto action = static_cast<std::int32_t>(a);
        const double free = (1.0 - rho[s]) * policy[s * actions + a];
        const double engaged = rho[s] * sigma[s * actions + a];
        if (free + engaged == 0.0 || !mdp.IsApplicable(state, action)) continue;
        // Interacting, the move completes with `completion`; otherwise the agent stays.
        scratch[s] += flow * engaged * (1.0 - completion);
        const double moving = flow * (free + engaged * completion);
        for (int k = 0; k < mdp.SuccessorCount(state, action); ++k) {
          scratch[static_cast<std::size_t>(mdp.Next(state, action, k))] += moving * mdp.Probability(state, action, k);
        }
      }
    }
    double change = 0.0, largest = 0.0;
    for (std::size_t s = 0; s < states; ++s) {
      const double d = Abs(scratch[s] - mu[s]);
      change = d > change ? d : change;
      largest = scratch[s] > largest ? scratch[s] : largest;
      mu[s] = scratch[s];
    }
    if (!IsFinite(change)) return Status::kNumericalFailure;
    if (change <= tolerance * (1.0 + largest)) return Status::kOk;
  }
  return Status::kNumericalFailure;
}

}  // namespace irl
