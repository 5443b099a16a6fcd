#pragma once
/// \file
/// Exact E-steps of Hidden Data EM (section 4.3, Eq. 4.8): the expected feature counts of the
/// demonstrations with their hidden states and actions completed under the current model,
///   phi-hat^{Z|Y}_k = (1 / N) sum_Y sum_Z Pr(Z | Y; theta) sum_{(s, a) in Y u Z} w_t phi_k(s, a),
/// where a complete trajectory X = (s_0, a_0, ..., s_{L-1}, a_{L-1}) has probability
/// mu0(s_0) prod_t pi_t(a_t | s_t) prod_t T(s_t, a_t, s_{t+1}) under the learner's policy.
///
/// Two ways, which agree to rounding:
/// - `ExpectationByEnumeration`: every completion Z listed and weighed; exponential in the
///   number of hidden steps (section 4.3.2), the dissertation's baseline;
/// - `ExpectationByForwardBackward`: the chain over (s_t, a_t) with the observation model of
///   section 6.3.1 (Eqs. 6.10, 6.11), O(L S A K) per trajectory.
///
/// A hidden state may be any state, or only the states marked in an optional candidate mask
/// (the observer knows where it cannot see). Both fill a DemonstrationStatistics (counts, the
/// posterior distribution of first states, step weights) and optionally the per-step
/// state-action marginals Pr~(s, a; t) averaged over trajectories (horizon * S * A), which the
/// stochastic M-steps use, and the log-likelihood of the observations.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// What an E-step reads besides the demonstrations.
struct EStepModel {
  /// pi(a | s): stationary (S * A) or time-indexed (H * S * A, slice k with H - k steps to go;
  /// step t of a trajectory uses PolicySlice(H, StepsToGo(...), t), demonstrations.hpp).
  std::span<const double> policy{};
  /// Distribution of s_0 before observation; the MDP's initial distribution when empty. It
  /// weighs hidden first states only: a trajectory whose first state is observed is conditioned
  /// on it, since a log may start in the middle of an episode, where the start distribution
  /// says nothing (it may even be 0 there).
  std::span<const double> start{};
  /// Optional: 1 for states where the agent can be when hidden, either one mask for every
  /// trajectory (S entries) or one per trajectory (N * S, trajectory i at [i * S, (i + 1) * S),
  /// for occlusion that changes between trajectories, such as a moving UAV's). Empty: any state.
  std::span<const std::uint8_t> hidden_candidates{};
  /// Step weights are discount^t, as in ComputeDemonstrationStatistics.
  double discount = 1.0;
  /// Added to pi(a | s) of every applicable action (a trembling hand), so that an observed
  /// action that the current weights make all but impossible (exp underflows to 0 for strong
  /// weights) does not make the observations impossible. 0 gives the exact model.
  double action_floor = 1e-12;
};

/// Where an E-step writes. `step_marginals` is optional (horizon * S * A, by policy slice: step t
/// of a trajectory at slice PolicySlice(horizon, to_go, t)).
struct EStepOutput {
  DemonstrationStatistics* stats = nullptr;
  std::span<double> step_marginals{};
  double log_likelihood = 0.0;  ///< sum over trajectories of log Pr(Y_i)
};

/// Scratch: per-step messages for the longest trajectory.
struct EStepWorkspace {
  std::span<double> alpha{};    ///< max_length * S * A
  std::span<double> beta{};     ///< S * A
  std::span<double> beta_next{};  ///< S * A
  std::span<double> message{};  ///< S
  std::span<double> scale{};    ///< max_length
  std::span<Step> completion{};     ///< max_length (enumeration)
  std::span<std::int32_t> hidden_index{};  ///< 2 * max_length (enumeration: which variables vary)
  int max_length = 0;

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, int max_length) {
    const std::size_t rows = z.rows();
    const auto l = static_cast<std::size_t>(max_length);
    return ArenaBytes<double>(l * rows) + 2 * ArenaBytes<double>(rows) +
           ArenaBytes<double>(static_cast<std::size_t>(z.states)) + ArenaBytes<double>(l) +
           ArenaBytes<Step>(l) + ArenaBytes<std::int32_t>(2 * l);
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, int length_capacity) {
    const std::size_t rows = z.rows();
    const auto l = static_cast<std::size_t>(length_capacity);
    alpha = arena.Allocate<double>(l * rows);
    beta = arena.Allocate<double>(rows);
    beta_next = arena.Allocate<double>(rows);
    message = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    scale = arena.Allocate<double>(l);
    completion = arena.Allocate<Step>(l);
    hidden_index = arena.Allocate<std::int32_t>(2 * l);
    max_length = length_capacity;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

/// discount^t by repeated multiplication (the same bits on every target).
inline double DiscountPower(double discount, std::size_t t) {
  double p = 1.0;
  for (std::size_t k = 0; k < t; ++k) p *= discount;
  return p;
}

/// The hidden-state mask that applies to trajectory i (see EStepModel::hidden_candidates).
inline std::span<const std::uint8_t> CandidatesFor(std::span<const std::uint8_t> candidates, std::int32_t i,
                                                   std::size_t states) {
  if (candidates.size() <= states) return candidates;
  return candidates.subspan(static_cast<std::size_t>(i) * states, states);
}

/// pi_t(a | s) plus the floor for an applicable row, 0 for an inapplicable one.
inline double ActionWeight(const MdpView& mdp, std::span<const double> pi, std::size_t row, double floor) {
  return mdp.successor_count[row] != 0 ? pi[row] + floor : 0.0;
}

/// The policy slice that step t of a trajectory with `to_go` steps to go uses (PolicySlice).
inline std::span<const double> PolicyAt(const MdpView& mdp, std::span<const double> policy, std::size_t to_go,
                                        std::size_t t) {
  const std::size_t rows = mdp.sizes.rows();
  return policy.subspan(PolicySlice(policy.size() / rows, to_go, t) * rows, rows);
}

/// The forward recursion's transition step, shared by the exact E-step and Gibbs' block draws:
/// message(s') = sum over rows (s, a) of alpha(s, a) T(s, a, s'), alpha over S * A. O(S A K).
inline void PushStateActionMass(const MdpView& mdp, const double* alpha, std::span<double> message) {
  const auto slots = static_cast<std::size_t>(mdp.max_successors());
  for (double& m : message) m = 0.0;
  for (std::size_t row = 0; row < mdp.sizes.rows(); ++row) {
    if (alpha[row] == 0.0) continue;
    for (std::size_t k = 0; k < mdp.successor_count[row]; ++k) {
      message[static_cast<std::size_t>(mdp.next[row * slots + k])] += alpha[row] * mdp.probability[row * slots + k];
    }
  }
}

/// Prior weight of s_0 = s for a trajectory whose first step is `first` (EStepModel::start).
inline double StartWeight(std::span<const double> mu0, const Step& first, std::size_t s) {
  return first.state_observed() ? 1.0 : mu0[s];
}

/// Evidence of step x for the pair (s, a): 1 if consistent with what was observed.
inline bool Consistent(const Step& x, std::int32_t s, std::int32_t a,
                       std::span<const std::uint8_t> candidates) {
  if (x.state_observed()) {
    if (s != x.state) return false;
  } else if (!candidates.empty() && candidates[static_cast<std::size_t>(s)] == 0) {
    return false;
  }
  return !x.action_observed() || a == x.action;
}

/// Checks sizes shared by both E-steps and clears the outputs.
inline Status BeginEStep(const MdpView& mdp, const TrajectoryStorage& set, const EStepModel& model,
                         EStepOutput& out, int* horizon) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const std::size_t rows = mdp.sizes.rows();
  if (out.stats == nullptr || set.size() == 0 || model.policy.empty() || model.policy.size() % rows != 0 ||
      (!model.start.empty() && model.start.size() != states) ||
      (!model.hidden_candidates.empty() && model.hidden_candidates.size() != states &&
       model.hidden_candidates.size() != states * static_cast<std::size_t>(set.size())) ||
      !(model.discount >= 0.0 && model.discount <= 1.0)) {
    return Status::kInvalidArgument;
  }
  IRL_RETURN_IF_ERROR(ValidateTrajectories(mdp, set));
  DemonstrationStatistics& stats = *out.stats;
  if (stats.feature_counts.size() != static_cast<std::size_t>(mdp.num_features()) ||
      stats.start.size() != states) {
    return Status::kInvalidArgument;
  }
  int longest = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const auto length = static_cast<int>(set.Trajectory(i).size());
    longest = length > longest ? length : longest;
  }
  if (longest < 1) return Status::kInvalidArgument;
  if (static_cast<std::size_t>(longest) > stats.step_weights.size() ||
      static_cast<std::size_t>(longest) * states > stats.entry.size()) {
    return Status::kCapacityExceeded;
  }
  if (!out.step_marginals.empty() && out.step_marginals.size() < static_cast<std::size_t>(longest) * rows) {
    return Status::kCapacityExceeded;
  }
  for (double& c : stats.feature_counts) c = 0.0;
  for (double& p : stats.start) p = 0.0;
  for (double& w : stats.step_weights) w = 0.0;
  for (double& e : stats.entry) e = 0.0;
  for (double& m : out.step_marginals) m = 0.0;
  stats.horizon = longest;
  stats.trajectories = set.size();
  stats.used_steps = set.total_steps();
  out.log_likelihood = 0.0;
  const double share = 1.0 / static_cast<double>(set.size());
  for (std::int32_t i = 0; i < set.size(); ++i) {
    double w = share;
    for (std::size_t t = 0; t < set.Trajectory(i).size(); ++t) {
      stats.step_weights[t] += w;
      w *= model.discount;
    }
  }
  *horizon = longest;
  return Status::kOk;
}

/// Adds the marginal Pr(s_t = s, a_t = a | Y) = weight of step t of a trajectory with `to_go`
/// steps to go to the outputs (its first state to the entry of its slice, DemonstrationStatistics).
inline void AddMarginal(const MdpView& mdp, EStepOutput& out, std::size_t to_go, std::size_t t,
                        std::size_t row, double weight, double step_weight) {
  DemonstrationStatistics& stats = *out.stats;
  const auto features = static_cast<std::size_t>(mdp.num_features());
  for (std::size_t f = 0; f < features; ++f) {
    stats.feature_counts[f] += weight * step_weight * mdp.features[row * features + f];
  }
  const auto horizon = static_cast<std::size_t>(stats.horizon);
  if (t == 0) {
    const std::size_t s = row / static_cast<std::size_t>(mdp.num_actions());
    stats.start[s] += weight;
    if (!stats.entry.empty()) stats.entry[(horizon - to_go) * stats.start.size() + s] += weight;
  }
  if (!out.step_marginals.empty()) {
    out.step_marginals[PolicySlice(horizon, to_go, t) * mdp.sizes.rows() + row] += weight;
  }
}

}  // namespace detail

/// Exact E-step by enumerating every completion of every trajectory. Fails with
/// kCapacityExceeded if a trajectory has more than `max_completions` completions or is longer
/// than the workspace, kNumericalFailure if some trajectory has probability 0 under the model.
[[nodiscard]] inline Status ExpectationByEnumeration(const MdpView& mdp, const TrajectoryStorage& set,
                                                     const EStepModel& model, std::uint64_t max_completions,
                                                     EStepWorkspace& w, EStepOutput& out) {
  int horizon = 0;
  IRL_RETURN_IF_ERROR(detail::BeginEStep(mdp, set, model, out, &horizon));
  if (horizon > w.max_length) return Status::kCapacityExceeded;
  const std::span<const double> mu0 = model.start.empty() ? mdp.initial : model.start;
  const double share = 1.0 / static_cast<double>(set.size());
  const auto states = mdp.num_states();
  const auto actions = mdp.num_actions();
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> y = set.Trajectory(i);
    const std::size_t length = y.size();
    const std::size_t to_go = StepsToGo(mdp, y, static_cast<std::size_t>(horizon));
    const std::span<const std::uint8_t> mask =
        detail::CandidatesFor(model.hidden_candidates, i, static_cast<std::size_t>(states));
    // Variables that vary: index 2t is s_t, 2t + 1 is a_t.
    std::size_t vary = 0;
    std::uint64_t completions = 1;
    for (std::size_t t = 0; t < length; ++t) {
      w.completion[t] = y[t];
      if (!y[t].state_observed()) {
        w.hidden_index[vary++] = static_cast<std::int32_t>(2 * t);
        w.completion[t].state = 0;
        completions = completions > max_completions / static_cast<std::uint64_t>(states)
                          ? max_completions + 1
                          : completions * static_cast<std::uint64_t>(states);
      }
      if (!y[t].action_observed()) {
        w.hidden_index[vary++] = static_cast<std::int32_t>(2 * t + 1);
        w.completion[t].action = 0;
        completions = completions > max_completions / static_cast<std::uint64_t>(actions)
                          ? max_completions + 1
                          : completions * static_cast<std::uint64_t>(actions);
      }
    }
    if (completions > max_completions) return Status::kCapacityExceeded;
    // First pass: the total probability; second pass: the weighted marginals.
    double total = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t v = 0; v < vary; ++v) {
        const auto index = static_cast<std::size_t>(w.hidden_index[v]);
        if (index % 2 == 0) {
          w.completion[index / 2].state = 0;
        } else {
          w.completion[index / 2].action = 0;
        }
      }
      for (;;) {
        // Probability of the current completion.
        double p = detail::StartWeight(mu0, y[0], static_cast<std::size_t>(w.completion[0].state));
        for (std::size_t t = 0; t < length && p > 0.0; ++t) {
          const Step& x = w.completion[t];
          if (!detail::Consistent(y[t], x.state, x.action, mask) ||
              !mdp.IsApplicable(x.state, x.action)) {
            p = 0.0;
            break;
          }
          p *= detail::ActionWeight(mdp, detail::PolicyAt(mdp, model.policy, to_go, t),
                                    mdp.Row(x.state, x.action), model.action_floor);
          if (t + 1 < length) p *= mdp.Transition(x.state, x.action, w.completion[t + 1].state);
        }
        if (pass == 0) {
          total += p;
        } else if (p > 0.0) {
          const double posterior = share * p / total;
          for (std::size_t t = 0; t < length; ++t) {
            const Step& x = w.completion[t];
            detail::AddMarginal(mdp, out, to_go, t, mdp.Row(x.state, x.action), posterior,
                                detail::DiscountPower(model.discount, t));
          }
        }
        // Next completion (odometer over the varying variables).
        std::size_t v = 0;
        for (; v < vary; ++v) {
          const auto index = static_cast<std::size_t>(w.hidden_index[v]);
          std::int32_t& value = index % 2 == 0 ? w.completion[index / 2].state : w.completion[index / 2].action;
          const std::int32_t limit = index % 2 == 0 ? states : actions;
          if (++value < limit) break;
          value = 0;
        }
        if (v == vary) break;
      }
      if (pass == 0) {
        if (!(total > 0.0)) return Status::kNumericalFailure;
        out.log_likelihood += Log(total);
      }
    }
  }
  return Status::kOk;
}

/// Exact E-step by forward-backward over the chain of (s_t, a_t) (Eqs. 6.10, 6.11), with
/// per-step scaling so that long trajectories do not underflow. Fails with kCapacityExceeded
/// (a trajectory longer than the workspace) or kNumericalFailure (an observation impossible
/// under the model).
[[nodiscard]] inline Status ExpectationByForwardBackward(const MdpView& mdp, const TrajectoryStorage& set,
                                                         const EStepModel& model, EStepWorkspace& w,
                                                         EStepOutput& out) {
  int horizon = 0;
  IRL_RETURN_IF_ERROR(detail::BeginEStep(mdp, set, model, out, &horizon));
  if (horizon > w.max_length) return Status::kCapacityExceeded;
  const std::span<const double> mu0 = model.start.empty() ? mdp.initial : model.start;
  const double share = 1.0 / static_cast<double>(set.size());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const std::size_t rows = mdp.sizes.rows();
  const auto slots = static_cast<std::size_t>(mdp.max_successors());
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> y = set.Trajectory(i);
    const std::size_t length = y.size();
    const std::size_t to_go = StepsToGo(mdp, y, static_cast<std::size_t>(horizon));
    const std::span<const std::uint8_t> mask = detail::CandidatesFor(model.hidden_candidates, i, states);
    // Forward: alpha_t(s, a) = e_t(s, a) pi_t(a | s) sum_{s', a'} alpha_{t-1}(s', a') T(s', a', s).
    for (std::size_t t = 0; t < length; ++t) {
      double* alpha = w.alpha.data() + t * rows;
      const std::span<const double> pi = detail::PolicyAt(mdp, model.policy, to_go, t);
      if (t == 0) {
        for (std::size_t s = 0; s < states; ++s) w.message[s] = detail::StartWeight(mu0, y[0], s);
      } else {
        detail::PushStateActionMass(mdp, w.alpha.data() + (t - 1) * rows, w.message.first(states));
      }
      double total = 0.0;
      for (std::size_t s = 0; s < states; ++s) {
        for (std::size_t a = 0; a < actions; ++a) {
          const std::size_t row = s * actions + a;
          const bool ok = w.message[s] != 0.0 &&
                          detail::Consistent(y[t], static_cast<std::int32_t>(s), static_cast<std::int32_t>(a), mask);
          alpha[row] = ok ? w.message[s] * detail::ActionWeight(mdp, pi, row, model.action_floor) : 0.0;
          total += alpha[row];
        }
      }
      if (!(total > 0.0)) return Status::kNumericalFailure;
      const double inverse = 1.0 / total;
      for (std::size_t row = 0; row < rows; ++row) alpha[row] *= inverse;
      w.scale[t] = total;
      out.log_likelihood += Log(total);
    }
    // Backward with the same scaling; marginals alpha_t * beta_t.
    for (std::size_t row = 0; row < rows; ++row) w.beta[row] = 1.0;
    for (std::size_t t = length; t-- > 0;) {
      const double* alpha = w.alpha.data() + t * rows;
      double normaliser = 0.0;
      for (std::size_t row = 0; row < rows; ++row) normaliser += alpha[row] * w.beta[row];
      if (!(normaliser > 0.0)) return Status::kNumericalFailure;
      const double step_weight = detail::DiscountPower(model.discount, t);
      for (std::size_t row = 0; row < rows; ++row) {
        const double m = alpha[row] * w.beta[row] / normaliser;
        if (m != 0.0) detail::AddMarginal(mdp, out, to_go, t, row, share * m, step_weight);
      }
      if (t == 0) break;
      // n(s) = sum_a e_t(s, a) pi_t(a | s) beta_t(s, a) / c_t; beta_{t-1}(s', a') = sum T n.
      const std::span<const double> pi = detail::PolicyAt(mdp, model.policy, to_go, t);
      for (std::size_t s = 0; s < states; ++s) {
        double n = 0.0;
        for (std::size_t a = 0; a < actions; ++a) {
          const std::size_t row = s * actions + a;
          if (detail::Consistent(y[t], static_cast<std::int32_t>(s), static_cast<std::int32_t>(a), mask)) {
            n += detail::ActionWeight(mdp, pi, row, model.action_floor) * w.beta[row];
          }
        }
        w.message[s] = n / w.scale[t];
      }
      for (std::size_t row = 0; row < rows; ++row) {
        double b = 0.0;
        for (std::size_t k = 0; k < mdp.successor_count[row]; ++k) {
          b += mdp.probability[row * slots + k] * w.message[static_cast<std::size_t>(mdp.next[row * slots + k])];
        }
        w.beta_next[row] = b;
      }
      for (std::size_t row = 0; row < rows; ++row) w.beta[row] = w.beta_next[row];
    }
  }
  return Status::kOk;
}

}  // namespace irl
