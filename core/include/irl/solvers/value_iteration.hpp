#pragma once
/// \file
/// Value iteration (Eq. 2.6): discounted to a tolerance, and finite-horizon with a time-indexed
/// policy.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/status.hpp"
#include "irl/detail/backup.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl {

/// How value iteration updates the values within a sweep.
///  - kJacobi: every state's backup reads the previous sweep's values (Eq. 2.6 as written).
///  - kGaussSeidel: in place, each backup reading the values already updated in this sweep,
///    the states visited in index order on odd sweeps and in reverse on even ones. Where states
///    are numbered along the paths the agent walks (a hallway, a grid), a forward and a
///    backward sweep carry a reward along a whole path, where Jacobi sweeps carry it one step.
///    On the patrol map (124 states, tolerance 1e-9) it takes 95 sweeps to Jacobi's 347, each
///    dearer (a backup waits for the one before), and solves in about 40 % of the time
///    (bench/core/solvers_benchmark.cpp, BM_PatrolValueIteration). The fixed point and the
///    stopping rule are the same, so both results lie within discount / (1 - discount) times
///    the stopping bound of the true values, and of each other within twice that; a greedy
///    choice between actions whose Q differ by less than that may differ.
enum class ValueIterationSweep : std::uint8_t { kJacobi, kGaussSeidel };

struct ValueIterationOptions {
  /// Stop when max_s |V_k(s) - V_{k-1}(s)| <= tolerance * (1 + max_s |V_k(s)|). The Bellman
  /// residual of the result is then at most discount times that bound.
  double tolerance = 1e-11;
  int max_iterations = 100000;
  /// Start from the values passed in rather than from zero.
  bool warm_start = false;
  /// How a sweep updates the values (ValueIterationSweep).
  ValueIterationSweep sweep = ValueIterationSweep::kJacobi;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (tolerance >= 0.0 && max_iterations >= 1 &&
            (sweep == ValueIterationSweep::kJacobi || sweep == ValueIterationSweep::kGaussSeidel))
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// Scratch for value iteration: one value per state.
struct ValueIterationWorkspace {
  std::span<double> next_values{};

  /// Bytes an Arena needs for `states` states.
  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t states) {
    return ArenaBytes<double>(static_cast<std::size_t>(states));
  }
  /// Carves the workspace; fails with kCapacityExceeded iff the arena is too small.
  [[nodiscard]] Status Create(Arena& arena, std::int32_t states) {
    next_values = arena.Allocate<double>(static_cast<std::size_t>(states));
    return next_values.empty() ? Status::kCapacityExceeded : Status::kOk;
  }
};

struct ValueIterationSummary {
  int iterations = 0;
  double final_change = 0.0;  ///< the last sweep's largest change of a state's value
  Termination termination = Termination::kIterationLimit;
};

namespace detail {

/// The backup max_a Q(s, a) of state `s` from the values `v` (-infinity if no action applies).
template <int kSlots>
inline double BestBackup(const MdpView& mdp, const double* reward, const double* v, std::int32_t s) {
  const int slots = mdp.max_successors();
  const std::int32_t actions = mdp.num_actions();
  const std::int32_t* next = mdp.next.data();
  const double* prob = mdp.probability.data();
  const std::uint8_t* count = mdp.successor_count.data();
  double best = -std::numeric_limits<double>::infinity();
  std::size_t row = static_cast<std::size_t>(s) * static_cast<std::size_t>(actions);
  for (std::int32_t a = 0; a < actions; ++a, ++row) {
    const std::size_t base = row * static_cast<std::size_t>(slots);
    const double q = reward[row] + mdp.discount * ExpectedValue<kSlots>(next + base, prob + base, v, slots);
    best = (count[row] != 0 && q > best) ? q : best;
  }
  return best;
}

/// One sweep V_out(s) = max_a Q(s, a) over the states in index order (`forward`) or in reverse;
/// returns max_s |V_out(s) - V_in(s)| and max_s |V_out|. With v_out distinct from v_in it is a
/// Jacobi sweep; with v_out == v_in it updates in place, each backup reading the values this
/// sweep already wrote (Gauss-Seidel).
template <int kSlots>
inline void HardSweep(const MdpView& mdp, const double* reward, const double* v_in, double* v_out, bool forward,
                      double* max_change, double* max_abs) {
  double change = 0.0;
  double largest = 0.0;
  const std::int32_t states = mdp.num_states();
  for (std::int32_t k = 0; k < states; ++k) {
    const std::int32_t s = forward ? k : states - 1 - k;
    const double best = BestBackup<kSlots>(mdp, reward, v_in, s);
    const double diff = Abs(best - v_in[s]);
    change = !(diff <= change) ? diff : change;  // a NaN difference wins, so it is caught
    const double magnitude = Abs(best);
    largest = magnitude > largest ? magnitude : largest;
    v_out[s] = best;
  }
  *max_change = change;
  *max_abs = largest;
}

/// Greedy policy from values: the first applicable action with the largest Q.
inline void GreedyPolicy(const MdpView& mdp, const double* reward, const double* values,
                         double discount, std::span<std::int32_t> policy) {
  const int slots = mdp.max_successors();
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    double best = -std::numeric_limits<double>::infinity();
    std::int32_t best_action = kHidden;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const std::size_t row = mdp.Row(s, a);
      if (mdp.successor_count[row] == 0) continue;
      const std::size_t base = row * static_cast<std::size_t>(slots);
      const double q = reward[row] + discount * ExpectedValueAny(mdp.next.data() + base,
                                                                 mdp.probability.data() + base,
                                                                 values, slots);
      if (best_action == kHidden || q > best) {
        best = q;
        best_action = a;
      }
    }
    policy[static_cast<std::size_t>(s)] = best_action;
  }
}

}  // namespace detail

/// Solves the discounted Bellman equation V(s) = max_a [R(s, a) + discount sum T V] by sweeps
/// (Jacobi or Gauss-Seidel: options.sweep) from V = 0 (or from `values` when warm-starting), and
/// writes the greedy policy (first maximising action). `reward` is R(s, a) row-major (S * A);
/// `values` has S entries, `policy` S entries or none. Requires discount < 1. Each sweep is O(S A K).
/// Fails with kInvalidOptions, kInvalidArgument (sizes, or discount >= 1), or kNumericalFailure
/// if a value becomes NaN or infinite.
[[nodiscard]] inline Status SolveValueIteration(const MdpView& mdp, std::span<const double> reward,
                                                const ValueIterationOptions& options,
                                                ValueIterationWorkspace& workspace,
                                                std::span<double> values,
                                                std::span<std::int32_t> policy,
                                                ValueIterationSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (reward.size() != mdp.sizes.rows() || values.size() != states ||
      (!policy.empty() && policy.size() != states) || workspace.next_values.size() < states ||
      !(mdp.discount < 1.0)) {
    return Status::kInvalidArgument;
  }
  ValueIterationSummary local;
  ValueIterationSummary& sum = summary != nullptr ? *summary : local;
  sum = ValueIterationSummary{};
  if (!options.warm_start) {
    for (double& v : values) v = 0.0;
  }
  double* current = values.data();
  double* scratch = workspace.next_values.data();
  sum.termination = Termination::kIterationLimit;
  detail::DispatchSlots(mdp.max_successors(), [&](auto k_const) {
    constexpr int kSlots = decltype(k_const)::value;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (options.deadline.Expired()) {
        sum.termination = Termination::kDeadline;
        break;
      }
      double change = 0.0;
      double largest = 0.0;
      if (options.sweep == ValueIterationSweep::kGaussSeidel) {
        detail::HardSweep<kSlots>(mdp, reward.data(), current, current, it % 2 == 0, &change, &largest);
      } else {
        detail::HardSweep<kSlots>(mdp, reward.data(), current, scratch, true, &change, &largest);
        double* t = current;
        current = scratch;
        scratch = t;
      }
      sum.iterations = it + 1;
      sum.final_change = change;
      if (!IsFinite(change) || !IsFinite(largest)) break;
      if (change <= options.tolerance * (1.0 + largest)) {
        sum.termination = Termination::kConverged;
        break;
      }
    }
  });
  if (current != values.data()) {
    for (std::size_t s = 0; s < states; ++s) values[s] = current[s];
  }
  for (const double v : values) {
    if (!IsFinite(v)) return Status::kNumericalFailure;
  }
  if (!policy.empty()) detail::GreedyPolicy(mdp, reward.data(), values.data(), mdp.discount, policy);
  return Status::kOk;
}

/// Finite-horizon value iteration: with h steps to go, V_h(s) = max_a [R(s, a) + discount sum T
/// V_{h-1}], V_0 = 0. Writes the values with `horizon` steps to go (S entries) and the
/// time-indexed policy `policy[t * S + s]` for t = 0 .. horizon-1 (t counted from the start, so
/// row t acts with horizon - t steps to go). The discount may be 1. O(horizon S A K).
/// Fails with kInvalidArgument on sizes or a horizon below 1, kCapacityExceeded if the
/// workspace is too small, or kNumericalFailure.
[[nodiscard]] inline Status SolveFiniteHorizonValueIteration(const MdpView& mdp,
                                                             std::span<const double> reward,
                                                             int horizon,
                                                             ValueIterationWorkspace& workspace,
                                                             std::span<double> values,
                                                             std::span<std::int32_t> policy) {
  const auto states = static_cast<std::size_t>(mdp.num_states());
  if (horizon < 1 || reward.size() != mdp.sizes.rows() || values.size() != states ||
      policy.size() != states * static_cast<std::size_t>(horizon)) {
    return Status::kInvalidArgument;
  }
  if (workspace.next_values.size() < states) return Status::kCapacityExceeded;
  for (double& v : values) v = 0.0;
  for (int t = horizon - 1; t >= 0; --t) {
    // The policy at step t is greedy with respect to the values with horizon - t - 1 to go.
    detail::GreedyPolicy(mdp, reward.data(), values.data(), mdp.discount,
                         policy.subspan(static_cast<std::size_t>(t) * states, states));
    double change = 0.0;
    double largest = 0.0;
    detail::HardSweep<0>(mdp, reward.data(), values.data(), workspace.next_values.data(), true, &change,
                         &largest);
    for (std::size_t s = 0; s < states; ++s) values[s] = workspace.next_values[s];
    if (!IsFinite(largest)) return Status::kNumericalFailure;
  }
  return Status::kOk;
}

}  // namespace irl
