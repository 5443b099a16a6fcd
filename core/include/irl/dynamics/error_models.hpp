#pragma once
/// \file
/// Error models for the probability mass 1 - T(s, a, psi(s, a)) that misses the intended
/// outcome (sections 5.4.1 and 7.3.2 of Bogert's dissertation), the choice among them by the
/// likelihood of the observed unintended transitions (Eq. 5.5), and the full transition function
/// of Eq. 5.6 built into an `MdpStorage`.
///
/// The four models, Pr(s' | s, a, m):
///  - Stop: all the mass to the current state s.
///  - Other Actions: 1 / n to psi(s, b) for each of the n other actions b != a that have a model
///    at s (repeats add up); with no other action, as Stop.
///  - Nearby States: equal mass to every state other than psi(s, a) whose position is within
///    `radius` of s's (s itself included, at distance 0); with none, as Stop. Needs positions.
///  - Uniform: 1 / (S - 1) to every state other than psi(s, a) (with one state, all to it).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// The candidate error models of section 7.3.2.
enum class ErrorModel : std::uint8_t { kStop = 0, kOtherActions, kNearbyStates, kUniform };

inline constexpr int kErrorModelCount = 4;

/// "stop", "other_actions", "nearby", "uniform".
[[nodiscard]] constexpr const char* ErrorModelName(ErrorModel model) {
  switch (model) {
    case ErrorModel::kStop: return "stop";
    case ErrorModel::kOtherActions: return "other_actions";
    case ErrorModel::kNearbyStates: return "nearby";
    case ErrorModel::kUniform: return "uniform";
  }
  return "unknown";
}

/// State positions for the Nearby States model: xy[2 s], xy[2 s + 1] are state s's centre, in the
/// same unit as `radius` (metres in the dissertation, radius 1). Empty `xy` = no positions.
struct StatePositions {
  std::span<const double> xy{};
  double radius = 1.0;

  [[nodiscard]] bool available() const { return !xy.empty(); }
  [[nodiscard]] bool Near(std::int32_t a, std::int32_t b) const {
    const double dx = xy[2 * static_cast<std::size_t>(a)] - xy[2 * static_cast<std::size_t>(b)];
    const double dy = xy[2 * static_cast<std::size_t>(a) + 1] - xy[2 * static_cast<std::size_t>(b) + 1];
    return dx * dx + dy * dy <= radius * radius;
  }
};

namespace detail {

/// Calls emit(next_state, probability) for every outcome of error model m at (s, a), each with
/// positive probability; the probabilities sum to 1. Outcomes may repeat (Other Actions).
/// O(A) for Stop and Other Actions, O(S) for Nearby States and Uniform.
template <class Emit>
void ForEachErrorOutcome(ErrorModel m, const TransitionFeatureStorage& model, const StatePositions& positions,
                         std::int32_t s, std::int32_t a, Emit&& emit) {
  const std::int32_t intended = model.Intended(s, a);
  const std::int32_t states = model.num_states();
  switch (m) {
    case ErrorModel::kStop:
      emit(s, 1.0);
      return;
    case ErrorModel::kOtherActions: {
      int others = 0;
      for (std::int32_t b = 0; b < model.num_actions(); ++b) others += (b != a && model.HasModel(s, b)) ? 1 : 0;
      if (others == 0) {
        emit(s, 1.0);
        return;
      }
      for (std::int32_t b = 0; b < model.num_actions(); ++b) {
        if (b != a && model.HasModel(s, b)) emit(model.Intended(s, b), 1.0 / others);
      }
      return;
    }
    case ErrorModel::kNearbyStates: {
      int near = 0;
      for (std::int32_t x = 0; x < states; ++x) near += (x != intended && positions.Near(s, x)) ? 1 : 0;
      if (near == 0) {
        emit(s, 1.0);
        return;
      }
      for (std::int32_t x = 0; x < states; ++x) {
        if (x != intended && positions.Near(s, x)) emit(x, 1.0 / near);
      }
      return;
    }
    case ErrorModel::kUniform:
      if (states == 1) {
        emit(intended, 1.0);
        return;
      }
      for (std::int32_t x = 0; x < states; ++x) {
        if (x != intended) emit(x, 1.0 / (states - 1));
      }
      return;
  }
}

}  // namespace detail

/// Pr(next | s, a, m) (Eq. 5.5's term). Requires (s, a) to have a model and positions for
/// Nearby States (0 without them). O(A) or O(S).
[[nodiscard]] inline double ErrorModelProbability(ErrorModel m, const TransitionFeatureStorage& model,
                                                  const StatePositions& positions, std::int32_t s, std::int32_t a,
                                                  std::int32_t next) {
  if (m == ErrorModel::kNearbyStates && !positions.available()) return 0.0;
  double p = 0.0;
  detail::ForEachErrorOutcome(m, model, positions, s, a, [&](std::int32_t x, double w) {
    if (x == next) p += w;
  });
  return p;
}

/// The likelihood of each error model and the chosen one.
struct ErrorModelSelection {
  /// sum over the observed unintended transitions of log Pr(s' | s, a, m); -infinity when some
  /// transition is impossible under m, or m is unavailable (Nearby States without positions).
  double log_likelihood[kErrorModelCount] = {0.0, 0.0, 0.0, 0.0};
  bool available[kErrorModelCount] = {true, true, true, true};
  std::int32_t unintended_transitions = 0;
  ErrorModel best = ErrorModel::kStop;

  [[nodiscard]] double LogLikelihood(ErrorModel m) const { return log_likelihood[static_cast<int>(m)]; }
};

/// Scores every error model on the observed unintended transitions, triples (s, a, s') with
/// s' != psi(s, a), counted exactly as in ForEachObservedTransition (state and action observed
/// at t, state observed at t + 1), and chooses the one of highest likelihood (Eq. 5.5).
/// Eq. 5.5 as printed sums the probabilities Pr(s^{t+1} | s^t, a^t, m); we maximise the sum of
/// their logarithms instead, the log-likelihood of the triples, which is what "most likely"
/// means for independent observations (a sum of probabilities rewards a model that explains
/// many triples a little over one that explains them all). Ties go to the earlier model in
/// the order Stop, Other Actions, Nearby States, Uniform, so with no unintended transition at
/// all Stop is chosen. `positions`, if available, must have 2 S entries.
/// Fails with kInvalidArgument (positions' size, radius), kIndexOutOfRange. O(steps x S).
[[nodiscard]] inline Status ChooseErrorModel(const TransitionFeatureStorage& model,
                                             const TrajectoryStorage& trajectories, const StatePositions& positions,
                                             ErrorModelSelection* selection) {
  if (selection == nullptr) return Status::kInvalidArgument;
  if (positions.available() &&
      (positions.xy.size() != 2 * static_cast<std::size_t>(model.num_states()) || !(positions.radius >= 0.0))) {
    return Status::kInvalidArgument;
  }
  ErrorModelSelection& out = *selection;
  out = ErrorModelSelection{};
  constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();
  out.available[static_cast<int>(ErrorModel::kNearbyStates)] = positions.available();
  IRL_RETURN_IF_ERROR(ForEachObservedTransition(
      model, trajectories, [&](std::int32_t, std::int32_t s, std::int32_t a, std::int32_t next) -> Status {
        if (next == model.Intended(s, a)) return Status::kOk;
        ++out.unintended_transitions;
        for (int m = 0; m < kErrorModelCount; ++m) {
          if (!out.available[m]) continue;
          const double p = ErrorModelProbability(static_cast<ErrorModel>(m), model, positions, s, a, next);
          out.log_likelihood[m] += p > 0.0 ? Log(p) : kMinusInfinity;
        }
        return Status::kOk;
      }));
  for (int m = 0; m < kErrorModelCount; ++m) {
    if (!out.available[m]) out.log_likelihood[m] = kMinusInfinity;
  }
  int best = 0;
  for (int m = 1; m < kErrorModelCount; ++m) {
    if (out.available[m] && out.log_likelihood[m] > out.log_likelihood[best]) best = m;
  }
  out.best = static_cast<ErrorModel>(best);
  return Status::kOk;
}

/// Builds the full transition function of Eq. 5.6 into `out`:
///   T(s, a, s') = delta(s', psi(s, a)) T_I + (1 - T_I) Pr(s' | s, a, m),
///   T_I = prod_{tau in xi^{s,a}} probabilities[tau]     (Eq. 5.1),
/// for every state-action applicable in `base`; `base` also gives the sizes, features, initial
/// distribution and discount, which are copied. Outcomes of zero probability are left out, so a
/// row with T_I = 1 has one successor. `out` gets `successors` slots per state-action.
/// Fails with kCapacityExceeded when a row needs more than `successors` slots or `out` cannot
/// hold the sizes; kInvalidArgument when the model does not match `base` (see CheckAgainst),
/// `probabilities` has the wrong size, or Nearby States is asked for without positions;
/// kBadProbability when a probability is outside [0, 1]. O(S A (S + A + F)).
[[nodiscard]] inline Status BuildTransitionFunction(const MdpView& base, const TransitionFeatureStorage& model,
                                                    std::span<const double> probabilities, ErrorModel error_model,
                                                    const StatePositions& positions, std::int32_t successors,
                                                    MdpStorage& out) {
  if (model.CheckAgainst(base) != Status::kOk) return Status::kInvalidArgument;
  if (probabilities.size() != static_cast<std::size_t>(model.num_features())) return Status::kInvalidArgument;
  if (error_model == ErrorModel::kNearbyStates &&
      (!positions.available() || positions.xy.size() != 2 * static_cast<std::size_t>(base.num_states()))) {
    return Status::kInvalidArgument;
  }
  for (const double p : probabilities) {
    if (!(p >= 0.0 && p <= 1.0)) return Status::kBadProbability;
  }
  MdpSizes sizes = base.sizes;
  sizes.successors = successors;
  const Status reset = out.Reset(sizes, base.discount);
  if (reset != Status::kOk) return reset;
  IRL_RETURN_IF_ERROR(out.SetInitial(base.initial.first(static_cast<std::size_t>(base.num_states()))));
  for (std::int32_t s = 0; s < base.num_states(); ++s) {
    if (base.IsTerminal(s)) IRL_RETURN_IF_ERROR(out.SetTerminal(s));
    for (std::int32_t a = 0; a < base.num_actions(); ++a) {
      for (std::int32_t f = 0; f < base.num_features(); ++f) {
        IRL_RETURN_IF_ERROR(out.SetFeature(s, a, f, base.Feature(s, a, f)));
      }
      if (!base.HasTransitions(s, a)) continue;
      const double intended = model.IntendedProbability(s, a, probabilities);
      IRL_RETURN_IF_ERROR(out.AddTransition(s, a, model.Intended(s, a), intended));
      const double rest = 1.0 - intended;
      if (!(rest > 0.0)) continue;
      Status status = Status::kOk;
      detail::ForEachErrorOutcome(error_model, model, positions, s, a, [&](std::int32_t x, double w) {
        if (status != Status::kOk) return;
        double p = rest * w;
        p = p > 1.0 ? 1.0 : p;
        status = out.AddTransition(s, a, x, p);
      });
      if (status == Status::kTooManySuccessors) return Status::kCapacityExceeded;
      IRL_RETURN_IF_ERROR(status);
    }
  }
  return Status::kOk;
}

}  // namespace irl
