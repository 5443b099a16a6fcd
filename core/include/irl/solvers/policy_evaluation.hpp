#pragma once
/// \file
/// Exact policy evaluation, Q-values, and conversions between policy forms.
///
/// Policies come in two forms: deterministic, one action per state (`std::span<std::int32_t>`,
/// S entries), and stochastic, pi(a | s) row-major (`std::span<double>`, S * A entries, zero for
/// inapplicable actions).

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/detail/backup.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

/// Checks a deterministic policy: S entries, each an applicable action. Fails with
/// kInvalidArgument (size), kIndexOutOfRange or kNotApplicable. O(S).
[[nodiscard]] inline Status ValidateDeterministicPolicy(const MdpView& mdp,
                                                        std::span<const std::int32_t> policy) {
  if (policy.size() != static_cast<std::size_t>(mdp.num_states())) return Status::kInvalidArgument;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    const std::int32_t a = policy[static_cast<std::size_t>(s)];
    if (a < 0 || a >= mdp.num_actions()) return Status::kIndexOutOfRange;
    if (!mdp.IsApplicable(s, a)) return Status::kNotApplicable;
  }
  return Status::kOk;
}

/// Checks a stochastic policy: S * A entries in [0, 1], zero on inapplicable actions, each row
/// summing to 1 within 1e-6. O(S A).
[[nodiscard]] inline Status ValidateStochasticPolicy(const MdpView& mdp, std::span<const double> policy) {
  if (policy.size() != mdp.sizes.rows()) return Status::kInvalidArgument;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    double total = 0.0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const double p = policy[mdp.Row(s, a)];
      if (!(p >= 0.0 && p <= 1.0)) return Status::kBadProbability;
      if (p > 0.0 && !mdp.IsApplicable(s, a)) return Status::kNotApplicable;
      total += p;
    }
    if (Abs(total - 1.0) > kRowSumTolerance) return Status::kRowNotNormalised;
  }
  return Status::kOk;
}

/// pi(a | s) = 1 for a = policy[s], else 0.
[[nodiscard]] inline Status DeterministicToStochastic(const MdpView& mdp,
                                                      std::span<const std::int32_t> policy,
                                                      std::span<double> stochastic) {
  IRL_RETURN_IF_ERROR(ValidateDeterministicPolicy(mdp, policy));
  if (stochastic.size() != mdp.sizes.rows()) return Status::kInvalidArgument;
  for (double& p : stochastic) p = 0.0;
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    stochastic[mdp.Row(s, policy[static_cast<std::size_t>(s)])] = 1.0;
  }
  return Status::kOk;
}

/// The most probable action of each state (the first of equals).
[[nodiscard]] inline Status MostProbableActions(const MdpView& mdp, std::span<const double> stochastic,
                                                std::span<std::int32_t> policy) {
  if (stochastic.size() != mdp.sizes.rows() ||
      policy.size() != static_cast<std::size_t>(mdp.num_states())) {
    return Status::kInvalidArgument;
  }
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    std::int32_t best = kHidden;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (!mdp.IsApplicable(s, a)) continue;
      if (best == kHidden || stochastic[mdp.Row(s, a)] > stochastic[mdp.Row(s, best)]) best = a;
    }
    policy[static_cast<std::size_t>(s)] = best;
  }
  return Status::kOk;
}

/// Q(s, a) = R(s, a) + discount sum_s' T(s, a, s') V(s') for every applicable row; inapplicable
/// rows are set to 0 and carry no meaning. O(S A K).
[[nodiscard]] inline Status ComputeQValues(const MdpView& mdp, std::span<const double> reward,
                                           std::span<const double> values, std::span<double> q) {
  if (reward.size() != mdp.sizes.rows() || q.size() != mdp.sizes.rows() ||
      values.size() != static_cast<std::size_t>(mdp.num_states())) {
    return Status::kInvalidArgument;
  }
  for (double& v : q) v = 0.0;
  detail::ComputeQ(mdp, reward.data(), values.data(), mdp.discount, q.data());
  return Status::kOk;
}

/// How EvaluatePolicy solves (I - discount P_pi) V = R_pi.
enum class PolicyEvaluationMethod : std::uint8_t {
  /// Gaussian elimination on the dense S x S system: exact to rounding, O(S^3) time and S^2
  /// memory; for small MDPs (the firmware's, the experiments' random ones).
  kDense,
  /// Gauss-Seidel sweeps over the sparse transition table, in place: O(S A K) per sweep and no
  /// memory beyond V, to an error bound of `tolerance` (see PolicyEvaluationWorkspace). For any
  /// size the table fits in.
  kIterative,
};

/// Scratch for policy evaluation: for kDense the S x S system and its right-hand side; nothing
/// for kIterative, whose settings live here too.
struct PolicyEvaluationWorkspace {
  PolicyEvaluationMethod method = PolicyEvaluationMethod::kDense;
  std::span<double> matrix{};
  std::span<double> rhs{};
  /// kIterative: stop when the largest change of a sweep, delta, bounds the error of V,
  /// delta * discount / (1 - discount), below tolerance * max(1, max |V|): relative to the
  /// values' size, so that the test stays above their rounding.
  double tolerance = 1e-10;
  int max_sweeps = 1000000;  ///< kIterative: stop (termination kIterationLimit) after this many sweeps
  Deadline deadline{};       ///< kIterative: checked once per sweep (termination kDeadline)
  int sweeps = 0;            ///< kIterative: sweeps the last evaluation made
  Termination termination = Termination::kConverged;  ///< kIterative: how the last evaluation ended

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t states,
                                                   PolicyEvaluationMethod method = PolicyEvaluationMethod::kDense) {
    if (method == PolicyEvaluationMethod::kIterative) return 0;
    const auto n = static_cast<std::size_t>(states);
    return ArenaBytes<double>(n * n) + ArenaBytes<double>(n);
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t states,
                              PolicyEvaluationMethod how = PolicyEvaluationMethod::kDense) {
    method = how;
    if (how == PolicyEvaluationMethod::kIterative) return Status::kOk;
    const auto n = static_cast<std::size_t>(states);
    matrix = arena.Allocate<double>(n * n);
    rhs = arena.Allocate<double>(n);
    return (matrix.empty() || rhs.empty()) ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

/// Solves (I - discount P_pi) V = R_pi by Gaussian elimination with partial pivoting, where
/// prob(s, a) gives pi(a | s). O(S^3).
template <class PolicyProbability>
inline Status EvaluatePolicyExact(const MdpView& mdp, std::span<const double> reward,
                                  PolicyProbability&& prob, PolicyEvaluationWorkspace& workspace,
                                  std::span<double> values) {
  const auto n = static_cast<std::size_t>(mdp.num_states());
  if (reward.size() != mdp.sizes.rows() || values.size() != n) return Status::kInvalidArgument;
  if (workspace.matrix.size() < n * n || workspace.rhs.size() < n) return Status::kCapacityExceeded;
  if (!(mdp.discount < 1.0)) return Status::kInvalidArgument;
  double* m = workspace.matrix.data();
  double* b = workspace.rhs.data();
  for (std::size_t i = 0; i < n * n; ++i) m[i] = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    m[s * n + s] = 1.0;
    b[s] = 0.0;
    const auto state = static_cast<std::int32_t>(s);
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (!mdp.IsApplicable(state, a)) continue;
      const double p = prob(state, a);
      if (p == 0.0) continue;
      b[s] += p * reward[mdp.Row(state, a)];
      for (int k = 0; k < mdp.SuccessorCount(state, a); ++k) {
        const auto next = static_cast<std::size_t>(mdp.Next(state, a, k));
        m[s * n + next] -= mdp.discount * p * mdp.Probability(state, a, k);
      }
    }
  }
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < n; ++r) {
      if (Abs(m[r * n + col]) > Abs(m[pivot * n + col])) pivot = r;
    }
    if (!(Abs(m[pivot * n + col]) > 1e-300)) return Status::kNumericalFailure;
    if (pivot != col) {
      for (std::size_t c = 0; c < n; ++c) {
        const double t = m[col * n + c];
        m[col * n + c] = m[pivot * n + c];
        m[pivot * n + c] = t;
      }
      const double t = b[col];
      b[col] = b[pivot];
      b[pivot] = t;
    }
    const double inv = 1.0 / m[col * n + col];
    for (std::size_t r = col + 1; r < n; ++r) {
      const double factor = m[r * n + col] * inv;
      if (factor == 0.0) continue;
      for (std::size_t c = col; c < n; ++c) m[r * n + c] -= factor * m[col * n + c];
      b[r] -= factor * b[col];
    }
  }
  for (std::size_t i = n; i-- > 0;) {
    double x = b[i];
    for (std::size_t c = i + 1; c < n; ++c) x -= m[i * n + c] * values[c];
    values[i] = x / m[i * n + i];
    if (!IsFinite(values[i])) return Status::kNumericalFailure;
  }
  return Status::kOk;
}

/// Gauss-Seidel on V(s) = sum_a pi(a | s) (R(s, a) + discount sum_s' T(s, a, s') V(s')), from
/// V = 0, in state order, in place. Each sweep is a discount-contraction in the max norm, so
/// a sweep whose largest change is delta leaves an error of at most delta discount / (1 -
/// discount). A terminal state's exit slot has probability 0, so V there is sum_a pi R.
template <class PolicyProbability>
inline Status EvaluatePolicyIterative(const MdpView& mdp, std::span<const double> reward,
                                      PolicyProbability&& prob, PolicyEvaluationWorkspace& workspace,
                                      std::span<double> values) {
  const auto n = static_cast<std::size_t>(mdp.num_states());
  if (reward.size() != mdp.sizes.rows() || values.size() != n) return Status::kInvalidArgument;
  const double discount = mdp.discount;
  if (!(discount >= 0.0 && discount < 1.0) || !(workspace.tolerance > 0.0) || workspace.max_sweeps < 1) {
    return Status::kInvalidArgument;
  }
  for (double& v : values) v = 0.0;
  const double bound = discount / (1.0 - discount);
  workspace.sweeps = 0;
  workspace.termination = Termination::kConverged;
  while (workspace.sweeps < workspace.max_sweeps) {
    if (workspace.deadline.Expired()) {
      workspace.termination = Termination::kDeadline;
      return Status::kOk;
    }
    ++workspace.sweeps;
    double largest = 0.0;
    double size = 1.0;
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      double v = 0.0;
      for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
        if (!mdp.IsApplicable(s, a)) continue;
        const double p = prob(s, a);
        if (p == 0.0) continue;
        double next = 0.0;
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          next += mdp.Probability(s, a, k) * values[static_cast<std::size_t>(mdp.Next(s, a, k))];
        }
        v += p * (reward[mdp.Row(s, a)] + discount * next);
      }
      double& slot = values[static_cast<std::size_t>(s)];
      const double change = Abs(v - slot);
      if (change > largest || change != change) largest = change;
      if (Abs(v) > size) size = Abs(v);
      slot = v;
    }
    if (!IsFinite(largest)) return Status::kNumericalFailure;
    if (largest * bound < workspace.tolerance * size) return Status::kOk;
  }
  workspace.termination = Termination::kIterationLimit;
  return Status::kOk;
}

template <class PolicyProbability>
inline Status EvaluatePolicyWith(const MdpView& mdp, std::span<const double> reward, PolicyProbability&& prob,
                                 PolicyEvaluationWorkspace& workspace, std::span<double> values) {
  if (workspace.method == PolicyEvaluationMethod::kIterative) {
    return EvaluatePolicyIterative(mdp, reward, prob, workspace, values);
  }
  return EvaluatePolicyExact(mdp, reward, prob, workspace, values);
}

}  // namespace detail

/// V^pi for a stochastic policy: the solution of (I - discount P_pi) V = R_pi, by the workspace's
/// method (exact and O(S^3) for kDense, Gauss-Seidel to its tolerance for kIterative). Requires
/// discount < 1. Fails with kInvalidArgument, kCapacityExceeded, a policy validation status,
/// or kNumericalFailure (a singular system, or values that overflow). kIterative out of sweeps
/// returns kOk with workspace.termination kIterationLimit.
[[nodiscard]] inline Status EvaluatePolicy(const MdpView& mdp, std::span<const double> reward,
                                           std::span<const double> policy,
                                           PolicyEvaluationWorkspace& workspace,
                                           std::span<double> values) {
  IRL_RETURN_IF_ERROR(ValidateStochasticPolicy(mdp, policy));
  return detail::EvaluatePolicyWith(
      mdp, reward, [&](std::int32_t s, std::int32_t a) { return policy[mdp.Row(s, a)]; },
      workspace, values);
}

/// V^pi for a deterministic policy, as above.
[[nodiscard]] inline Status EvaluatePolicy(const MdpView& mdp, std::span<const double> reward,
                                           std::span<const std::int32_t> policy,
                                           PolicyEvaluationWorkspace& workspace,
                                           std::span<double> values) {
  IRL_RETURN_IF_ERROR(ValidateDeterministicPolicy(mdp, policy));
  return detail::EvaluatePolicyWith(
      mdp, reward,
      [&](std::int32_t s, std::int32_t a) {
        return policy[static_cast<std::size_t>(s)] == a ? 1.0 : 0.0;
      },
      workspace, values);
}

}  // namespace irl
