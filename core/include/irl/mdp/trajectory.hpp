#pragma once
/// \file
/// Trajectories whose state and action are each observed or hidden at every step, fixed-capacity
/// storage for sets of them, and seeded sampling from a policy with the integer sampler:
/// demonstrations (`SampleTrajectories`) and the policy projection by simulation
/// (`ProjectPolicyBySimulation`) used to predict where an agent will be.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

/// One time step; `kHidden` marks an occluded state or action.
struct Step {
  std::int32_t state = kHidden;
  std::int32_t action = kHidden;

  [[nodiscard]] bool state_observed() const { return state != kHidden; }
  [[nodiscard]] bool action_observed() const { return action != kHidden; }
  friend bool operator==(const Step&, const Step&) = default;
};

/// A set of trajectories over caller-owned arrays: trajectory i is the steps
/// [offsets[i], offsets[i + 1]) and belongs to agent agents[i]. Not copyable.
class TrajectoryStorage {
 public:
  TrajectoryStorage(const TrajectoryStorage&) = delete;
  TrajectoryStorage& operator=(const TrajectoryStorage&) = delete;

  void Clear() {
    count_ = 0;
    if (!offsets_.empty()) offsets_[0] = 0;
  }

  /// Starts a new, empty trajectory of `agent`. Fails with kCapacityExceeded when full.
  [[nodiscard]] Status Begin(std::int32_t agent = 0) {
    if (static_cast<std::size_t>(count_) + 1 >= offsets_.size()) return Status::kCapacityExceeded;
    agents_[static_cast<std::size_t>(count_)] = agent;
    offsets_[static_cast<std::size_t>(count_) + 1] = offsets_[static_cast<std::size_t>(count_)];
    ++count_;
    return Status::kOk;
  }

  /// Appends a step to the trajectory begun last. Fails with kInvalidArgument if none was begun,
  /// kCapacityExceeded when the step capacity is used up.
  [[nodiscard]] Status Append(Step step) {
    if (count_ == 0) return Status::kInvalidArgument;
    std::int32_t& end = offsets_[static_cast<std::size_t>(count_)];
    if (static_cast<std::size_t>(end) >= steps_.size()) return Status::kCapacityExceeded;
    steps_[static_cast<std::size_t>(end)] = step;
    ++end;
    return Status::kOk;
  }

  [[nodiscard]] std::int32_t size() const { return count_; }
  [[nodiscard]] std::int32_t total_steps() const {
    return count_ == 0 ? 0 : offsets_[static_cast<std::size_t>(count_)];
  }
  [[nodiscard]] std::span<const Step> Trajectory(std::int32_t i) const {
    const auto begin = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i)]);
    const auto end = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i) + 1]);
    return {steps_.data() + begin, end - begin};
  }
  [[nodiscard]] std::span<Step> MutableTrajectory(std::int32_t i) {
    const auto begin = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i)]);
    const auto end = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(i) + 1]);
    return {steps_.data() + begin, end - begin};
  }
  [[nodiscard]] std::int32_t Agent(std::int32_t i) const { return agents_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::size_t step_capacity() const { return steps_.size(); }
  [[nodiscard]] std::size_t trajectory_capacity() const {
    return offsets_.empty() ? 0 : offsets_.size() - 1;
  }

 protected:
  TrajectoryStorage() = default;
  ~TrajectoryStorage() = default;
  void Attach(std::span<Step> steps, std::span<std::int32_t> offsets, std::span<std::int32_t> agents) {
    steps_ = steps;
    offsets_ = offsets;
    agents_ = agents;
    Clear();
  }

 private:
  std::span<Step> steps_{};
  std::span<std::int32_t> offsets_{};
  std::span<std::int32_t> agents_{};
  std::int32_t count_ = 0;
};

/// Up to kMaxTrajectories trajectories with kMaxSteps steps in all, in fixed arrays.
template <int kMaxTrajectories, int kMaxSteps>
class FixedTrajectories : public TrajectoryStorage {
 public:
  static_assert(kMaxTrajectories >= 1 && kMaxSteps >= 1, "capacities must be positive");
  FixedTrajectories() { Attach(steps_, offsets_, agents_); }

 private:
  Step steps_[kMaxSteps]{};
  std::int32_t offsets_[kMaxTrajectories + 1]{};
  std::int32_t agents_[kMaxTrajectories]{};
};

/// Trajectory storage carved from an arena, for workspaces sized at run time.
class ArenaTrajectories : public TrajectoryStorage {
 public:
  ArenaTrajectories() = default;

  [[nodiscard]] static constexpr std::size_t Bytes(std::size_t trajectories, std::size_t steps) {
    return ArenaBytes<Step>(steps) + ArenaBytes<std::int32_t>(trajectories + 1) +
           ArenaBytes<std::int32_t>(trajectories);
  }
  /// Room for `trajectories` trajectories of `steps` steps in all.
  [[nodiscard]] Status Create(Arena& arena, std::size_t trajectories, std::size_t steps) {
    const std::span<Step> s = arena.Allocate<Step>(steps);
    const std::span<std::int32_t> offsets = arena.Allocate<std::int32_t>(trajectories + 1);
    const std::span<std::int32_t> agents = arena.Allocate<std::int32_t>(trajectories);
    if (arena.failed()) return Status::kCapacityExceeded;
    Attach(s, offsets, agents);
    return Status::kOk;
  }
};

/// Replaces the contents of `to` by the trajectories of `agent` in `from`, in order.
/// O(steps of `from`).
[[nodiscard]] inline Status CopyAgentTrajectories(const TrajectoryStorage& from, std::int32_t agent,
                                                  TrajectoryStorage& to) {
  to.Clear();
  for (std::int32_t i = 0; i < from.size(); ++i) {
    if (from.Agent(i) != agent) continue;
    IRL_RETURN_IF_ERROR(to.Begin(agent));
    for (const Step& x : from.Trajectory(i)) IRL_RETURN_IF_ERROR(to.Append(x));
  }
  return Status::kOk;
}

/// Whether any step of the set has its state or its action hidden. O(total steps).
[[nodiscard]] inline bool HasHiddenSteps(const TrajectoryStorage& set) {
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (const Step& x : set.Trajectory(i)) {
      if (!x.state_observed() || !x.action_observed()) return true;
    }
  }
  return false;
}

/// Checks every observed index of every trajectory against the MDP: states and actions in range,
/// observed actions applicable at observed states, and no step after an observed terminal state
/// (kAfterTerminal: a terminal state ends the episode, so it can only be a trajectory's last
/// step). Fills `trajectory` and `step` with the first offending place if given. O(total steps).
[[nodiscard]] inline Status ValidateTrajectories(const MdpView& mdp, const TrajectoryStorage& set,
                                                 std::int32_t* trajectory = nullptr,
                                                 std::int32_t* step = nullptr) {
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> steps = set.Trajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      const Step& x = steps[t];
      Status status = Status::kOk;
      if (x.state < kHidden || x.state >= mdp.num_states() || x.action < kHidden ||
          x.action >= mdp.num_actions()) {
        status = Status::kIndexOutOfRange;
      } else if (x.state_observed() && x.action_observed() && !mdp.IsApplicable(x.state, x.action)) {
        status = Status::kNotApplicable;
      } else if (x.state_observed() && t + 1 < steps.size() && mdp.IsTerminal(x.state)) {
        status = Status::kAfterTerminal;
      }
      if (status != Status::kOk) {
        if (trajectory != nullptr) *trajectory = i;
        if (step != nullptr) *step = static_cast<std::int32_t>(t);
        return status;
      }
    }
  }
  return Status::kOk;
}

/// Hides the state and the action at every step whose state is marked in `hidden`
/// (one flag per state): the observer cannot see the agent there. O(total steps).
[[nodiscard]] inline Status OccludeStates(std::span<const std::uint8_t> hidden, TrajectoryStorage& set) {
  for (std::int32_t i = 0; i < set.size(); ++i) {
    for (Step& x : set.MutableTrajectory(i)) {
      if (x.state == kHidden) continue;
      if (static_cast<std::size_t>(x.state) >= hidden.size()) return Status::kIndexOutOfRange;
      if (hidden[static_cast<std::size_t>(x.state)] != 0) x = Step{};
    }
  }
  return Status::kOk;
}

/// The MDP and a stochastic policy quantised for the integer sampler.
struct SamplingWorkspace {
  std::span<std::uint32_t> transitions{};  ///< S * A * K cumulative thresholds
  std::span<std::uint32_t> policy{};       ///< S * A
  std::span<std::uint32_t> initial{};      ///< S
  std::span<double> scratch{};             ///< max(S, A, K)

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z) {
    const std::size_t largest = Largest(z);
    return ArenaBytes<std::uint32_t>(z.slots()) + ArenaBytes<std::uint32_t>(z.rows()) +
           ArenaBytes<std::uint32_t>(static_cast<std::size_t>(z.states)) + ArenaBytes<double>(largest);
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z) {
    transitions = arena.Allocate<std::uint32_t>(z.slots());
    policy = arena.Allocate<std::uint32_t>(z.rows());
    initial = arena.Allocate<std::uint32_t>(static_cast<std::size_t>(z.states));
    scratch = arena.Allocate<double>(Largest(z));
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }

 private:
  static constexpr std::size_t Largest(const MdpSizes& z) {
    std::size_t n = static_cast<std::size_t>(z.states);
    if (static_cast<std::size_t>(z.actions) > n) n = static_cast<std::size_t>(z.actions);
    if (static_cast<std::size_t>(z.successors) > n) n = static_cast<std::size_t>(z.successors);
    return n;
  }
};

/// Quantises T, pi and the initial distribution (or `start`, if not empty) into the workspace.
/// O(S A K).
[[nodiscard]] inline Status PrepareSampling(const MdpView& mdp, std::span<const double> policy,
                                            std::span<const double> start,
                                            SamplingWorkspace& workspace) {
  const MdpSizes& z = mdp.sizes;
  const auto states = static_cast<std::size_t>(z.states);
  const auto actions = static_cast<std::size_t>(z.actions);
  const auto slots = static_cast<std::size_t>(z.successors);
  if (policy.size() != z.rows() || (!start.empty() && start.size() != states)) {
    return Status::kInvalidArgument;
  }
  if (workspace.transitions.size() < z.slots() || workspace.policy.size() < z.rows() ||
      workspace.initial.size() < states || workspace.scratch.size() < states ||
      workspace.scratch.size() < actions || workspace.scratch.size() < slots) {
    return Status::kCapacityExceeded;
  }
  for (std::size_t row = 0; row < z.rows(); ++row) {
    const std::size_t count = mdp.successor_count[row];
    if (count == 0 || (count == 1 && mdp.probability[row * slots] == 0.0)) continue;  // none, or an exit
    IRL_RETURN_IF_ERROR(QuantiseWeights(mdp.probability.subspan(row * slots, count),
                                        workspace.transitions.subspan(row * slots, count)));
  }
  for (std::size_t s = 0; s < states; ++s) {
    for (std::size_t a = 0; a < actions; ++a) {
      const std::size_t row = s * actions + a;
      workspace.scratch[a] = mdp.successor_count[row] != 0 ? policy[row] : 0.0;
    }
    IRL_RETURN_IF_ERROR(QuantiseWeights(workspace.scratch.first(actions),
                                        workspace.policy.subspan(s * actions, actions)));
  }
  return QuantiseWeights(start.empty() ? mdp.initial : start, workspace.initial.first(states));
}

namespace detail {

inline std::int32_t SampleAction(const MdpView& mdp, const SamplingWorkspace& w, std::int32_t s,
                                 Rng& rng) {
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  return static_cast<std::int32_t>(
      SampleQuantised(w.policy.subspan(static_cast<std::size_t>(s) * actions, actions), rng));
}

inline std::int32_t SampleNext(const MdpView& mdp, const SamplingWorkspace& w, std::int32_t s,
                               std::int32_t a, Rng& rng) {
  const std::size_t row = mdp.Row(s, a);
  const auto slots = static_cast<std::size_t>(mdp.max_successors());
  const std::uint32_t k =
      SampleQuantised(w.transitions.subspan(row * slots, mdp.successor_count[row]), rng);
  return mdp.next[row * slots + k];
}

}  // namespace detail

/// Appends `count` trajectories of at most `length` fully observed steps of `agent` to `set`:
/// s_0 from the prepared start distribution, a_t ~ pi(. | s_t), s_{t+1} ~ T(s_t, a_t, .). An
/// episode that reaches a terminal state ends after its step there, so it may be shorter than
/// `length`. Draws from `rng` in that order, so a seed fixes the result on every target.
/// O(count length A).
[[nodiscard]] inline Status SampleTrajectories(const MdpView& mdp, const SamplingWorkspace& workspace,
                                               int count, int length, Rng& rng,
                                               TrajectoryStorage& set, std::int32_t agent = 0) {
  if (count < 0 || length < 1) return Status::kInvalidArgument;
  const auto states = static_cast<std::size_t>(mdp.num_states());
  for (int i = 0; i < count; ++i) {
    IRL_RETURN_IF_ERROR(set.Begin(agent));
    auto s = static_cast<std::int32_t>(SampleQuantised(workspace.initial.first(states), rng));
    for (int t = 0; t < length; ++t) {
      const std::int32_t a = detail::SampleAction(mdp, workspace, s, rng);
      IRL_RETURN_IF_ERROR(set.Append(Step{s, a}));
      if (mdp.IsTerminal(s)) break;
      s = detail::SampleNext(mdp, workspace, s, a, rng);
    }
  }
  return Status::kOk;
}

/// Policy projection by simulation: runs `rollouts` simulations of `horizon` steps from the
/// prepared start distribution and writes occupancy[t * S + s], the share of rollouts in state s
/// at step t (a rollout that ends in a terminal state is counted nowhere after it). Used to
/// predict where a watched agent will be. O(rollouts horizon A).
[[nodiscard]] inline Status ProjectPolicyBySimulation(const MdpView& mdp,
                                                      const SamplingWorkspace& workspace,
                                                      int horizon, int rollouts, Rng& rng,
                                                      std::span<double> occupancy) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (horizon < 1 || rollouts < 1 || occupancy.size() != states * static_cast<std::size_t>(horizon)) {
    return Status::kInvalidArgument;
  }
  for (double& o : occupancy) o = 0.0;
  const double share = 1.0 / static_cast<double>(rollouts);
  for (int r = 0; r < rollouts; ++r) {
    auto s = static_cast<std::int32_t>(SampleQuantised(workspace.initial.first(states), rng));
    for (int t = 0; t < horizon; ++t) {
      occupancy[static_cast<std::size_t>(t) * states + static_cast<std::size_t>(s)] += share;
      if (t + 1 == horizon || mdp.IsTerminal(s)) break;
      const std::int32_t a = detail::SampleAction(mdp, workspace, s, rng);
      s = detail::SampleNext(mdp, workspace, s, a, rng);
    }
  }
  return Status::kOk;
}

}  // namespace irl
