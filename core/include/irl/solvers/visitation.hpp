#pragma once
/// \file
/// State-visitation frequencies of a stochastic policy: discounted (Eq. 2.8,
/// mu(s') = mu0(s') + discount sum_s T(s, pi(s), s') mu(s)) and per time step over a horizon
/// (Eq. 6.14, mu_t(s) = sum_s' sum_a T(s', a, s) pi(a | s') mu_{t-1}(s'), mu = sum_t mu_t), and
/// the expected feature counts sum_s mu(s) sum_a pi(a | s) phi(s, a) built on them.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

struct VisitationOptions {
  /// Discounted only: stop when max_s |mu_k - mu_{k-1}| <= tolerance * (1 + max_s mu_k).
  double tolerance = 1e-12;
  int max_iterations = 100000;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (tolerance >= 0.0 && max_iterations >= 1) ? Status::kOk : Status::kInvalidOptions;
  }
};

/// Scratch: two distributions over states.
struct VisitationWorkspace {
  std::span<double> current{};
  std::span<double> next{};

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t states) {
    return 2 * ArenaBytes<double>(static_cast<std::size_t>(states));
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t states) {
    current = arena.Allocate<double>(static_cast<std::size_t>(states));
    next = arena.Allocate<double>(static_cast<std::size_t>(states));
    return (current.empty() || next.empty()) ? Status::kCapacityExceeded : Status::kOk;
  }
};

struct VisitationSummary {
  int iterations = 0;
  double final_change = 0.0;
  Termination termination = Termination::kIterationLimit;
};

namespace detail {

/// out(s') = sum_s sum_a pi(a | s) T(s, a, s') in(s). O(S A K).
inline void PushForward(const MdpView& mdp, std::span<const double> policy, const double* in,
                        double* out) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto slots = static_cast<std::size_t>(mdp.max_successors());
  for (std::size_t s = 0; s < states; ++s) out[s] = 0.0;
  for (std::size_t s = 0; s < states; ++s) {
    const double mass = in[s];
    if (mass == 0.0) continue;
    for (std::size_t row = s * static_cast<std::size_t>(mdp.num_actions());
         row < (s + 1) * static_cast<std::size_t>(mdp.num_actions()); ++row) {
      const double pa = policy[row] * mass;
      if (pa == 0.0 || mdp.successor_count[row] == 0) continue;
      for (std::size_t k = 0; k < mdp.successor_count[row]; ++k) {
        out[mdp.next[row * slots + k]] += pa * mdp.probability[row * slots + k];
      }
    }
  }
}

}  // namespace detail

/// Discounted visitation (Eq. 2.8) from the MDP's initial distribution (or `start`, S entries,
/// if not empty), by fixed-point iteration; the result sums to 1 / (1 - discount), less what
/// terminal states end. Requires discount < 1 and a valid stochastic policy (S * A). O(S A K)
/// per iteration.
[[nodiscard]] inline Status ComputeDiscountedVisitation(const MdpView& mdp, std::span<const double> policy,
                                                       const VisitationOptions& options,
                                                       VisitationWorkspace& workspace,
                                                       std::span<double> visitation,
                                                       VisitationSummary* summary,
                                                       std::span<const double> start = {}) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (policy.size() != mdp.sizes.rows() || visitation.size() != states || !(mdp.discount < 1.0) ||
      (!start.empty() && start.size() != states)) {
    return Status::kInvalidArgument;
  }
  const std::span<const double> mu0 = start.empty() ? mdp.initial : start;
  if (workspace.next.size() < states) return Status::kCapacityExceeded;
  VisitationSummary local;
  VisitationSummary& sum = summary != nullptr ? *summary : local;
  sum = VisitationSummary{};
  for (std::size_t s = 0; s < states; ++s) visitation[s] = mu0[s];
  for (int it = 0; it < options.max_iterations; ++it) {
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    detail::PushForward(mdp, policy, visitation.data(), workspace.next.data());
    double change = 0.0;
    double largest = 0.0;
    for (std::size_t s = 0; s < states; ++s) {
      const double v = mu0[s] + mdp.discount * workspace.next[s];
      const double diff = Abs(v - visitation[s]);
      change = diff > change ? diff : change;
      largest = v > largest ? v : largest;
      visitation[s] = v;
    }
    sum.iterations = it + 1;
    sum.final_change = change;
    if (!IsFinite(change)) return Status::kNumericalFailure;
    if (change <= options.tolerance * (1.0 + largest)) {
      sum.termination = Termination::kConverged;
      break;
    }
  }
  return Status::kOk;
}

/// Per-time-step visitation over `horizon` steps (Eq. 6.14): mu_0 is the initial distribution
/// (or `start`, if not empty), mu_t the state distribution after t steps. Writes the total
/// mu = sum_{t < horizon} mu_t into `visitation` (it sums to `horizon`) and, if `per_step` is not
/// empty, mu_t into per_step[t * S + s]. O(horizon S A K).
[[nodiscard]] inline Status ComputeHorizonVisitation(const MdpView& mdp, std::span<const double> policy,
                                                    int horizon, std::span<const double> start,
                                                    VisitationWorkspace& workspace,
                                                    std::span<double> visitation,
                                                    std::span<double> per_step) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (horizon < 1 || policy.size() != mdp.sizes.rows() || visitation.size() != states ||
      (!start.empty() && start.size() != states) ||
      (!per_step.empty() && per_step.size() != states * static_cast<std::size_t>(horizon))) {
    return Status::kInvalidArgument;
  }
  if (workspace.current.size() < states || workspace.next.size() < states) {
    return Status::kCapacityExceeded;
  }
  double* current = workspace.current.data();
  double* next = workspace.next.data();
  const std::span<const double> mu0 = start.empty() ? mdp.initial : start;
  for (std::size_t s = 0; s < states; ++s) {
    current[s] = mu0[s];
    visitation[s] = mu0[s];
  }
  if (!per_step.empty()) {
    for (std::size_t s = 0; s < states; ++s) per_step[s] = current[s];
  }
  for (int t = 1; t < horizon; ++t) {
    detail::PushForward(mdp, policy, current, next);
    for (std::size_t s = 0; s < states; ++s) visitation[s] += next[s];
    if (!per_step.empty()) {
      for (std::size_t s = 0; s < states; ++s) per_step[static_cast<std::size_t>(t) * states + s] = next[s];
    }
    double* tmp = current;
    current = next;
    next = tmp;
  }
  for (std::size_t s = 0; s < states; ++s) {
    if (!IsFinite(visitation[s])) return Status::kNumericalFailure;
  }
  return Status::kOk;
}

/// Expected feature counts sum_s visitation(s) sum_a pi(a | s) phi_f(s, a) (section 2.3.1),
/// `counts` with F entries. O(S A F).
[[nodiscard]] inline Status ExpectedFeatureCounts(const MdpView& mdp, std::span<const double> policy,
                                                 std::span<const double> visitation,
                                                 std::span<double> counts) {
  const auto features = static_cast<std::size_t>(mdp.num_features());
  if (policy.size() != mdp.sizes.rows() ||
      visitation.size() != static_cast<std::size_t>(mdp.num_states()) || counts.size() != features) {
    return Status::kInvalidArgument;
  }
  for (double& c : counts) c = 0.0;
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  for (std::size_t s = 0, row = 0; s < static_cast<std::size_t>(mdp.num_states()); ++s) {
    for (std::size_t a = 0; a < actions; ++a, ++row) {
      const double weight = policy[row] * visitation[s];
      if (weight == 0.0) continue;
      for (std::size_t f = 0; f < features; ++f) counts[f] += weight * mdp.features[row * features + f];
    }
  }
  return Status::kOk;
}

/// Expected feature counts of a stationary (S * A) or time-indexed (horizon * S * A) stochastic
/// policy over `horizon` steps from `start` (S entries; the MDP's initial distribution if empty):
///   counts_f = sum_t step_weight[t] sum_s mu_t(s) sum_a pi_t(a | s) phi_f(s, a),
/// with mu_0 = start and mu_{t+1}(s') = sum_s sum_a mu_t(s) pi_t(a | s) T(s, a, s') (Eq. 6.14).
/// `step_weights` (horizon entries, or empty for all ones) weights each step, e.g. by the share of
/// demonstrations still running at step t, times discount^t. If `per_step` is not empty it
/// receives mu_t (horizon * S). O(horizon S A (K + F)).
[[nodiscard]] inline Status ExpectedFeatureCountsOverHorizon(const MdpView& mdp,
                                                            std::span<const double> policy,
                                                            int horizon,
                                                            std::span<const double> start,
                                                            std::span<const double> step_weights,
                                                            VisitationWorkspace& workspace,
                                                            std::span<double> counts,
                                                            std::span<double> per_step = {}) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto features = static_cast<std::size_t>(mdp.num_features());
  const std::size_t rows = mdp.sizes.rows();
  const auto h = static_cast<std::size_t>(horizon);
  const bool time_indexed = policy.size() == rows * h && horizon > 1;
  if (horizon < 1 || (!time_indexed && policy.size() != rows) || counts.size() != features ||
      (!start.empty() && start.size() != states) || (!step_weights.empty() && step_weights.size() != h) ||
      (!per_step.empty() && per_step.size() != states * h)) {
    return Status::kInvalidArgument;
  }
  if (workspace.current.size() < states || workspace.next.size() < states) return Status::kCapacityExceeded;
  double* current = workspace.current.data();
  double* next = workspace.next.data();
  const std::span<const double> mu0 = start.empty() ? mdp.initial : start;
  for (std::size_t s = 0; s < states; ++s) current[s] = mu0[s];
  for (double& c : counts) c = 0.0;
  for (std::size_t t = 0; t < h; ++t) {
    const std::span<const double> pi = time_indexed ? policy.subspan(t * rows, rows) : policy;
    const double weight = step_weights.empty() ? 1.0 : step_weights[t];
    if (!per_step.empty()) {
      for (std::size_t s = 0; s < states; ++s) per_step[t * states + s] = current[s];
    }
    if (weight != 0.0) {
      const auto actions = static_cast<std::size_t>(mdp.num_actions());
      for (std::size_t s = 0, row = 0; s < states; ++s) {
        const double state_mass = weight * current[s];
        for (std::size_t a = 0; a < actions; ++a, ++row) {
          const double mass = state_mass * pi[row];
          if (mass == 0.0) continue;
          for (std::size_t f = 0; f < features; ++f) counts[f] += mass * mdp.features[row * features + f];
        }
      }
    }
    if (t + 1 < h) {
      detail::PushForward(mdp, pi, current, next);
      double* tmp = current;
      current = next;
      next = tmp;
    }
  }
  for (const double c : counts) {
    if (!IsFinite(c)) return Status::kNumericalFailure;
  }
  return Status::kOk;
}

/// Expected feature counts of episodes that enter a time-indexed policy at several slices
/// (DemonstrationStatistics::entry): with nu_0 = entry_0 and
///   nu_k(s') = entry_k(s') + discount sum_s sum_a nu_{k-1}(s) pi_{k-1}(a | s) T(s, a, s'),
///   counts_f = sum_k sum_s nu_k(s) sum_a pi_k(a | s) phi_f(s, a),
/// so an episode that enters at slice k is weighted by discount^(j - k) at slice j, and a terminal
/// state's mass flows nowhere. This is the gradient of sum_k sum_s entry_k(s) V_k(s) of
/// SolveFiniteHorizonSoftValueIteration. `policy` has horizon * S * A entries and `entry`
/// horizon * S. O(horizon S A (K + F)).
[[nodiscard]] inline Status ExpectedFeatureCountsFromEntries(const MdpView& mdp, std::span<const double> policy,
                                                            int horizon, std::span<const double> entry,
                                                            double discount, VisitationWorkspace& workspace,
                                                            std::span<double> counts) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const auto features = static_cast<std::size_t>(mdp.num_features());
  const std::size_t rows = mdp.sizes.rows();
  const auto h = static_cast<std::size_t>(horizon);
  if (horizon < 1 || policy.size() != rows * h || entry.size() != states * h || counts.size() != features ||
      !(discount >= 0.0 && discount <= 1.0)) {
    return Status::kInvalidArgument;
  }
  if (workspace.current.size() < states || workspace.next.size() < states) return Status::kCapacityExceeded;
  double* nu = workspace.current.data();
  double* pushed = workspace.next.data();
  for (double& c : counts) c = 0.0;
  for (std::size_t k = 0; k < h; ++k) {
    const std::span<const double> pi = policy.subspan(k * rows, rows);
    if (k == 0) {
      for (std::size_t s = 0; s < states; ++s) nu[s] = entry[s];
    } else {
      detail::PushForward(mdp, policy.subspan((k - 1) * rows, rows), nu, pushed);
      for (std::size_t s = 0; s < states; ++s) nu[s] = entry[k * states + s] + discount * pushed[s];
    }
    for (std::size_t s = 0, row = 0; s < states; ++s) {
      for (std::size_t a = 0; a < actions; ++a, ++row) {
        const double weight = nu[s] * pi[row];
        if (weight == 0.0) continue;
        for (std::size_t f = 0; f < features; ++f) counts[f] += weight * mdp.features[row * features + f];
      }
    }
  }
  for (const double c : counts) {
    if (!IsFinite(c)) return Status::kNumericalFailure;
  }
  return Status::kOk;
}

}  // namespace irl
