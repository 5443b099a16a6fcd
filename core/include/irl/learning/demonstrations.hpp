#pragma once
/// \file
/// What the learner extracts from demonstrations before optimising: the empirical feature
/// counts phi-hat (section 2.3.1; averaged over trajectories, each the sum over its steps), the
/// distribution of first states, and per-step weights (the share of trajectories still running
/// at step t, times discount^t).
///
/// Episodes that end, and logs cut short. A trajectory whose last step is in a terminal state
/// is a finished episode: its agent acted until the episode ended, so the model gives it the
/// full horizon H (the longest trajectory's length) from its first step, and its paths that
/// have not ended when the data's did go on in the model. Any other trajectory was cut short
/// (the log stopped, not the task): the model takes it as an episode of its own length L_i, an
/// agent with L_i steps to go at its first step. Either way the counts are matched over the
/// steps seen, and the dual and its gradient are one function (maxent.hpp).
///
/// One time-indexed policy of H slices serves every trajectory: slice k is the policy with
/// H - k steps to go, so a trajectory with `to_go` steps to go at its first step (StepsToGo)
/// starts at slice H - to_go and its step t uses slice H - to_go + t (PolicySlice). `entry`
/// holds, for each slice k, the distribution of the first states of the trajectories that start
/// there; the MaxEnt dual is sum_k sum_s entry_k(s) V_k(s) - theta . phi-hat, and its gradient
/// pushes entry_k forward through the slices (ExpectedFeatureCountsFromEntries).
///
/// Hidden steps are handled as the baselines of chapter 4 need:
/// - kRequireComplete: plain MaxEnt IRL on complete data; any hidden step fails with kHiddenData;
/// - kDropHidden: "MaxEnt IRL" of section 4.4.2, hidden steps removed from the trajectories (the
///   observed steps close up, so trajectories get shorter);
/// - kObservedOnly: IRL* (Eq. 4.1), counts over observed steps at their own time index; a step
///   whose state or action is hidden contributes nothing.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

enum class HiddenSteps : std::uint8_t { kRequireComplete, kDropHidden, kObservedOnly };

/// Steps to go at the first step of a trajectory of `length` model steps whose last step is
/// `last`, in a model of `horizon` steps: `horizon` if the episode finished (the last state is
/// observed and terminal), `length` if it was cut short (see the file comment). O(1).
[[nodiscard]] inline std::size_t StepsToGo(const MdpView& mdp, const Step& last, std::size_t length,
                                           std::size_t horizon) {
  return last.state_observed() && mdp.IsTerminal(last.state) ? horizon : length;
}

/// StepsToGo of a trajectory of `horizon` or fewer steps, taken as they are (an empty one has 0).
[[nodiscard]] inline std::size_t StepsToGo(const MdpView& mdp, std::span<const Step> steps, std::size_t horizon) {
  return steps.empty() ? 0 : StepsToGo(mdp, steps.back(), steps.size(), horizon);
}

/// The slice of a policy of `slices` time slices that step t of a trajectory with `to_go` steps
/// to go at its first step uses: slices - to_go + t, the policy with to_go - t steps to go (see
/// the file comment). A stationary policy (one slice) serves every step; a trajectory with more
/// steps to go than the policy has slices uses slice 0 until the rest fit. O(1).
[[nodiscard]] constexpr std::size_t PolicySlice(std::size_t slices, std::size_t to_go, std::size_t t) {
  return slices + t >= to_go ? slices + t - to_go : 0;
}

/// Caller-owned results; spans sized by Create().
struct DemonstrationStatistics {
  std::span<double> feature_counts{};  ///< F: phi-hat per trajectory
  std::span<double> start{};           ///< S: distribution of first states
  std::span<double> step_weights{};    ///< max_horizon: weight of step t (see horizon)
  /// max_horizon * S: entry[k * S + s], the share of trajectories that start at slice k
  /// (k = horizon - StepsToGo) in state s; sums to 1, and over k to `start`.
  std::span<double> entry{};
  int horizon = 0;                     ///< steps to match, <= max_horizon
  int trajectories = 0;
  int used_steps = 0;                  ///< steps that contributed to feature_counts

  /// kStartOnly leaves `entry` empty: enough for the stationary MaxEnt program, which matches
  /// from `start` alone, and max_horizon x S doubles smaller (what a microcontroller's learner
  /// saves; the finite-horizon program, ComputeDemonstrationStatistics and the single-agent
  /// E-steps need kEntries, and refuse start-only statistics with kCapacityExceeded).
  enum class Slices : std::uint8_t { kEntries, kStartOnly };

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, int max_horizon,
                                                   Slices slices = Slices::kEntries) {
    return ArenaBytes<double>(static_cast<std::size_t>(z.features > 0 ? z.features : 1)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.states)) +
           ArenaBytes<double>(static_cast<std::size_t>(max_horizon)) +
           (slices == Slices::kEntries
                ? ArenaBytes<double>(static_cast<std::size_t>(max_horizon) * static_cast<std::size_t>(z.states))
                : 0);
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, int max_horizon, Slices slices = Slices::kEntries) {
    feature_counts = arena.Allocate<double>(static_cast<std::size_t>(z.features));
    start = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    step_weights = arena.Allocate<double>(static_cast<std::size_t>(max_horizon));
    entry = slices == Slices::kEntries
                ? arena.Allocate<double>(static_cast<std::size_t>(max_horizon) * static_cast<std::size_t>(z.states))
                : std::span<double>{};
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
  /// The first `horizon` step weights.
  [[nodiscard]] std::span<const double> weights() const {
    return std::span<const double>(step_weights).first(static_cast<std::size_t>(horizon));
  }
  /// The entries of the first `horizon` slices (horizon * S).
  [[nodiscard]] std::span<const double> entries() const {
    return std::span<const double>(entry).first(static_cast<std::size_t>(horizon) * start.size());
  }
};

/// Fills `stats` from `set` (which must pass ValidateTrajectories). `discount` weights step t by
/// discount^t on both sides of the matching (1 for the undiscounted MaxEnt program). Fails with
/// kInvalidArgument (empty set, discount outside [0, 1]), kHiddenData (kRequireComplete), or
/// kCapacityExceeded when a trajectory is longer than step_weights. O(total steps * F).
[[nodiscard]] inline Status ComputeDemonstrationStatistics(const MdpView& mdp,
                                                           const TrajectoryStorage& set,
                                                           HiddenSteps hidden, double discount,
                                                           DemonstrationStatistics& stats) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto features = static_cast<std::size_t>(mdp.num_features());
  if (set.size() == 0 || !(discount >= 0.0 && discount <= 1.0)) return Status::kInvalidArgument;
  if (stats.feature_counts.size() != features || stats.start.size() != states) {
    return Status::kInvalidArgument;
  }
  IRL_RETURN_IF_ERROR(ValidateTrajectories(mdp, set));
  // The length the model gives trajectory i: its steps, or its observed steps when hidden ones
  // are dropped.
  auto model_length = [&](std::int32_t i) {
    const std::span<const Step> steps = set.Trajectory(i);
    if (hidden != HiddenSteps::kDropHidden) return steps.size();
    std::size_t n = 0;
    for (const Step& x : steps) n += (x.state_observed() && x.action_observed()) ? 1 : 0;
    return n;
  };
  // The last step the model sees of trajectory i (its last observed one when hidden are dropped).
  auto last_step = [&](std::int32_t i) {
    const std::span<const Step> steps = set.Trajectory(i);
    if (hidden != HiddenSteps::kDropHidden) return steps.empty() ? Step{} : steps.back();
    for (std::size_t t = steps.size(); t-- > 0;) {
      if (steps[t].state_observed() && steps[t].action_observed()) return steps[t];
    }
    return Step{};
  };
  std::size_t longest = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::size_t length = model_length(i);
    longest = length > longest ? length : longest;
  }
  if (longest > stats.step_weights.size() || longest * states > stats.entry.size()) {
    return Status::kCapacityExceeded;
  }
  for (double& c : stats.feature_counts) c = 0.0;
  for (double& p : stats.start) p = 0.0;
  for (double& w : stats.step_weights) w = 0.0;
  for (double& e : stats.entry) e = 0.0;
  stats.horizon = 0;
  stats.used_steps = 0;
  stats.trajectories = set.size();
  const double share = 1.0 / static_cast<double>(set.size());
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> steps = set.Trajectory(i);
    double* entry = stats.entry.data() + (longest - StepsToGo(mdp, last_step(i), model_length(i), longest)) * states;
    std::size_t position = 0;  // time index given to the next used step
    bool start_set = false;
    for (std::size_t t = 0; t < steps.size(); ++t) {
      const Step& x = steps[t];
      const bool observed = x.state_observed() && x.action_observed();
      if (!observed) {
        if (hidden == HiddenSteps::kRequireComplete) return Status::kHiddenData;
        if (hidden == HiddenSteps::kObservedOnly) ++position;
        continue;
      }
      if (!start_set) {
        if (position == 0) {
          entry[static_cast<std::size_t>(x.state)] += share;
        } else {
          for (std::size_t s = 0; s < states; ++s) entry[s] += share * mdp.initial[s];
        }
        start_set = true;
      }
      double weight = 1.0;
      for (std::size_t k = 0; k < position; ++k) weight *= discount;
      const std::size_t row = mdp.Row(x.state, x.action);
      for (std::size_t f = 0; f < features; ++f) {
        stats.feature_counts[f] += share * weight * mdp.features[row * features + f];
      }
      ++stats.used_steps;
      ++position;
    }
    if (!start_set && model_length(i) > 0) {
      for (std::size_t s = 0; s < states; ++s) entry[s] += share * mdp.initial[s];
    }
    // The model side runs this trajectory for `length` steps.
    double weight = share;
    for (std::size_t t = 0; t < model_length(i); ++t) {
      stats.step_weights[t] += weight;
      weight *= discount;
    }
  }
  stats.horizon = static_cast<int>(longest);
  if (stats.horizon == 0) return Status::kHiddenData;  // nothing observed at all
  for (std::size_t k = 0; k < longest; ++k) {
    for (std::size_t s = 0; s < states; ++s) stats.start[s] += stats.entry[k * states + s];
  }
  return Status::kOk;
}

}  // namespace irl
