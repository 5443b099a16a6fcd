#pragma once
/// \file
/// The DBN_EM baseline of section 7.3.1 of Bogert's dissertation: the transition function as a
/// two-slice state-action-state dynamic Bayesian network whose table T(s, a, s') is learned from
/// trajectories with hidden steps by expectation-maximisation, with no transition features.
///
/// Model and assumptions.
///  - The candidates: T(s, a, .) is restricted to the successors listed in the given MDP's row
///    of (s, a) (its probabilities are ignored unless `start_from_given`); an observed transition
///    to a state outside the row is impossible, and a trajectory containing one is skipped.
///  - Hidden states are summed out by forward-backward over each trajectory with the current T,
///    over the states that can be hidden: `hidden_states` flags them (e.g. the occluded states),
///    or, if it is empty, every state. Occlusion is not random: a hidden step means the agent was
///    where it cannot be seen, and letting hidden steps sit in visible states biases every row
///    that leads into occlusion toward its other outcomes.
///  - Actions: an observed action is taken as given (a state where it is not applicable is then
///    impossible); at a step whose action is hidden the action is drawn from the action model
///    pi(a | s), uniform over the applicable actions unless the caller gives one; pi is not
///    learned. An observed action at a hidden state selects that action in every state where
///    it is applicable.
///  - The first state, when hidden, is drawn from the MDP's initial distribution.
///  - M-step: T(s, a, s') = (expected count + pseudo_count) / row total; a row with no expected
///    count and no pseudo-count keeps its previous values (so a never-visited row stays at its
///    start, uniform over its candidates by default: DBN_EM learns nothing there).

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// Settings of LearnTransitionsDbnEm.
struct DbnEmOptions {
  int max_iterations = 200;
  double tolerance = 1e-8;       ///< stop when no T(s, a, s') changes by more than this
  double pseudo_count = 0.0;     ///< Dirichlet pseudo-count added to every candidate
  bool start_from_given = false;  ///< start from the MDP's probabilities instead of uniform rows
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (max_iterations >= 1 && tolerance >= 0.0 && pseudo_count >= 0.0 && IsFinite(pseudo_count))
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// How a DBN_EM run went.
struct DbnEmSummary {
  int iterations = 0;
  double log_likelihood = 0.0;   ///< log Pr(observations | T) of the used trajectories, last E-step
  double final_change = 0.0;     ///< largest |Delta T| of the last M-step
  std::int32_t skipped_trajectories = 0;  ///< impossible under the candidates (last E-step)
  Termination termination = Termination::kIterationLimit;
};

/// Memory for LearnTransitionsDbnEm: forward and backward messages for trajectories of up to
/// `max_length` steps, and expected counts for every candidate slot.
struct DbnEmWorkspace {
  std::span<double> alpha{};   ///< max_length x S
  std::span<double> beta{};    ///< max_length x S
  std::span<double> scale{};   ///< max_length
  std::span<double> counts{};  ///< S A K
  std::span<double> actions{};  ///< S A, the action model at one step

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& sizes, std::int32_t max_length) {
    const auto l = static_cast<std::size_t>(max_length > 0 ? max_length : 1);
    const auto s = static_cast<std::size_t>(sizes.states > 0 ? sizes.states : 1);
    return 2 * ArenaBytes<double>(l * s) + ArenaBytes<double>(l) + ArenaBytes<double>(sizes.slots()) +
           ArenaBytes<double>(sizes.rows());
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& sizes, std::int32_t max_length) {
    if (max_length < 1 || sizes.states < 1) return Status::kInvalidArgument;
    const auto l = static_cast<std::size_t>(max_length);
    const auto s = static_cast<std::size_t>(sizes.states);
    alpha = arena.Allocate<double>(l * s);
    beta = arena.Allocate<double>(l * s);
    scale = arena.Allocate<double>(l);
    counts = arena.Allocate<double>(sizes.slots());
    actions = arena.Allocate<double>(sizes.rows());
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

/// pi_t(a | s) into `out` (S A): the observed action, or the action model over applicable ones.
inline void StepActionModel(const MdpView& mdp, std::span<const double> action_model, std::int32_t observed,
                            std::span<double> out) {
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    const std::size_t base = static_cast<std::size_t>(s) * actions;
    double total = 0.0;
    for (std::size_t a = 0; a < actions; ++a) {
      const bool applicable = mdp.successor_count[base + a] != 0;
      double w = 0.0;
      if (observed != kHidden) {
        w = (applicable && static_cast<std::int32_t>(a) == observed) ? 1.0 : 0.0;
      } else if (applicable) {
        w = action_model.empty() ? 1.0 : action_model[base + a];
      }
      out[base + a] = w;
      total += w;
    }
    if (observed == kHidden && total > 0.0) {
      for (std::size_t a = 0; a < actions; ++a) out[base + a] /= total;
    }
  }
}

}  // namespace detail

/// Learns T(s, a, s') over the candidates of `candidates` by EM (see the file comment) and
/// writes it into `probability`, in `candidates`' slot layout (S A K entries; slots past a row's
/// successor count are left 0). `action_model`, if not empty, has S A entries, pi(a | s) up to a
/// per-state factor. `hidden_states`, if not empty, has S flags: the states a hidden step can be in. Every trajectory must have at most the workspace's max_length steps.
/// On a deadline, returns kOk with the last complete M-step's table and Termination::kDeadline.
/// Fails with kInvalidOptions, kInvalidArgument (sizes), kCapacityExceeded (workspace or a
/// trajectory too long), kIndexOutOfRange (trajectory indices). O(iterations x steps x S A K).
[[nodiscard]] inline Status LearnTransitionsDbnEm(const MdpView& candidates, const TrajectoryStorage& trajectories,
                                                  std::span<const double> action_model,
                                                  std::span<const std::uint8_t> hidden_states, const DbnEmOptions& options,
                                                  DbnEmWorkspace& workspace, std::span<double> probability,
                                                  DbnEmSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  DbnEmSummary local;
  DbnEmSummary& sum = summary != nullptr ? *summary : local;
  sum = DbnEmSummary{};
  const MdpSizes& z = candidates.sizes;
  const auto states = static_cast<std::size_t>(z.states);
  const auto actions = static_cast<std::size_t>(z.actions);
  const auto slots = static_cast<std::size_t>(z.successors);
  if (probability.size() != z.slots() || (!action_model.empty() && action_model.size() != z.rows()) ||
      (!hidden_states.empty() && hidden_states.size() != states)) {
    return Status::kInvalidArgument;
  }
  if (workspace.counts.size() < z.slots() || workspace.actions.size() < z.rows() || states == 0) {
    return Status::kCapacityExceeded;
  }
  const std::size_t max_length = workspace.scale.size();
  if (workspace.alpha.size() < max_length * states || workspace.beta.size() < max_length * states) {
    return Status::kCapacityExceeded;
  }
  IRL_RETURN_IF_ERROR(ValidateTrajectories(candidates, trajectories));
  for (std::int32_t i = 0; i < trajectories.size(); ++i) {
    if (trajectories.Trajectory(i).size() > max_length) return Status::kCapacityExceeded;
  }
  // A terminal state's exit rows stay as they are: no transition follows them.
  auto exit_row = [&](std::size_t row) {
    return candidates.successor_count[row] == 1 && candidates.probability[row * slots] == 0.0;
  };
  for (std::size_t row = 0; row < z.rows(); ++row) {
    const std::size_t count = exit_row(row) ? 0 : candidates.successor_count[row];
    for (std::size_t k = 0; k < slots; ++k) {
      probability[row * slots + k] =
          k < count ? (options.start_from_given ? candidates.probability[row * slots + k]
                                                : 1.0 / static_cast<double>(count))
                    : 0.0;
    }
  }
  const std::span<double> pi = workspace.actions.first(z.rows());
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      return Status::kOk;
    }
    for (std::size_t k = 0; k < z.slots(); ++k) workspace.counts[k] = 0.0;
    double log_likelihood = 0.0;
    std::int32_t skipped = 0;
    for (std::int32_t i = 0; i < trajectories.size(); ++i) {
      const std::span<const Step> steps = trajectories.Trajectory(i);
      const std::size_t length = steps.size();
      if (length == 0) continue;
      auto alpha = [&](std::size_t t) { return workspace.alpha.subspan(t * states, states); };
      auto beta = [&](std::size_t t) { return workspace.beta.subspan(t * states, states); };
      auto allowed = [&](std::size_t t, std::size_t s) {
        return steps[t].state == kHidden ? (hidden_states.empty() || hidden_states[s] != 0)
                                         : static_cast<std::size_t>(steps[t].state) == s;
      };
      // Forward, scaled so that each alpha_t sums to 1.
      bool possible = true;
      double c = 0.0;
      for (std::size_t s = 0; s < states; ++s) {
        const double a0 = allowed(0, s) ? candidates.initial[s] : 0.0;
        alpha(0)[s] = a0;
        c += a0;
      }
      if (!(c > 0.0)) possible = false;
      workspace.scale[0] = c;
      if (possible) {
        for (std::size_t s = 0; s < states; ++s) alpha(0)[s] /= c;
      }
      for (std::size_t t = 0; possible && t + 1 < length; ++t) {
        detail::StepActionModel(candidates, action_model, steps[t].action, pi);
        const std::span<double> next = alpha(t + 1);
        for (std::size_t s = 0; s < states; ++s) next[s] = 0.0;
        for (std::size_t s = 0; s < states; ++s) {
          const double from = alpha(t)[s];
          if (from == 0.0) continue;
          for (std::size_t a = 0; a < actions; ++a) {
            const double w = from * pi[s * actions + a];
            if (w == 0.0) continue;
            const std::size_t row = s * actions + a;
            for (std::size_t k = 0; k < candidates.successor_count[row]; ++k) {
              const auto to = static_cast<std::size_t>(candidates.next[row * slots + k]);
              if (allowed(t + 1, to)) next[to] += w * probability[row * slots + k];
            }
          }
        }
        c = 0.0;
        for (std::size_t s = 0; s < states; ++s) c += next[s];
        if (!(c > 0.0)) {
          possible = false;
          break;
        }
        workspace.scale[t + 1] = c;
        for (std::size_t s = 0; s < states; ++s) next[s] /= c;
      }
      if (!possible) {
        ++skipped;
        continue;
      }
      for (std::size_t t = 0; t < length; ++t) log_likelihood += Log(workspace.scale[t]);
      // Backward, with the same scales, and the expected counts.
      for (std::size_t s = 0; s < states; ++s) beta(length - 1)[s] = 1.0;
      for (std::size_t t = length - 1; t-- > 0;) {
        detail::StepActionModel(candidates, action_model, steps[t].action, pi);
        const std::span<double> b = beta(t);
        const std::span<const double> b_next = beta(t + 1);
        const double inv = 1.0 / workspace.scale[t + 1];
        for (std::size_t s = 0; s < states; ++s) {
          double total = 0.0;
          for (std::size_t a = 0; a < actions; ++a) {
            const double w = pi[s * actions + a];
            if (w == 0.0) continue;
            const std::size_t row = s * actions + a;
            for (std::size_t k = 0; k < candidates.successor_count[row]; ++k) {
              const auto to = static_cast<std::size_t>(candidates.next[row * slots + k]);
              if (!allowed(t + 1, to)) continue;
              const double term = w * probability[row * slots + k] * b_next[to] * inv;
              total += term;
              workspace.counts[row * slots + k] += alpha(t)[s] * term;
            }
          }
          b[s] = total;
        }
      }
    }
    // M-step.
    double change = 0.0;
    for (std::size_t row = 0; row < z.rows(); ++row) {
      const std::size_t count = exit_row(row) ? 0 : candidates.successor_count[row];
      double total = 0.0;
      for (std::size_t k = 0; k < count; ++k) total += workspace.counts[row * slots + k] + options.pseudo_count;
      if (!(total > 0.0)) continue;
      for (std::size_t k = 0; k < count; ++k) {
        const double updated = (workspace.counts[row * slots + k] + options.pseudo_count) / total;
        const double delta = Abs(updated - probability[row * slots + k]);
        change = delta > change ? delta : change;
        probability[row * slots + k] = updated;
      }
    }
    sum.iterations = iteration + 1;
    sum.log_likelihood = log_likelihood;
    sum.skipped_trajectories = skipped;
    sum.final_change = change;
    if (!IsFinite(log_likelihood)) return Status::kNumericalFailure;
    if (change <= options.tolerance) {
      sum.termination = Termination::kConverged;
      return Status::kOk;
    }
  }
  sum.termination = Termination::kIterationLimit;
  return Status::kOk;
}

/// Copies `mdp` into `out` with its probabilities replaced by `probability` (same slot layout),
/// e.g. a DBN_EM table; successors of probability 0 are kept. Fails as MdpStorage's editors.
[[nodiscard]] inline Status CopyMdpWithProbabilities(const MdpView& mdp, std::span<const double> probability,
                                                     MdpStorage& out) {
  if (probability.size() != mdp.sizes.slots()) return Status::kInvalidArgument;
  IRL_RETURN_IF_ERROR(out.Reset(mdp.sizes, mdp.discount));
  IRL_RETURN_IF_ERROR(out.SetInitial(mdp.initial.first(static_cast<std::size_t>(mdp.num_states()))));
  const auto slots = static_cast<std::size_t>(mdp.max_successors());
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      for (std::int32_t f = 0; f < mdp.num_features(); ++f) {
        IRL_RETURN_IF_ERROR(out.SetFeature(s, a, f, mdp.Feature(s, a, f)));
      }
      const std::size_t row = mdp.Row(s, a);
      for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
        IRL_RETURN_IF_ERROR(out.AddTransition(s, a, mdp.Next(s, a, k),
                                              probability[row * slots + static_cast<std::size_t>(k)]));
      }
    }
  }
  return Status::kOk;
}

}  // namespace irl
