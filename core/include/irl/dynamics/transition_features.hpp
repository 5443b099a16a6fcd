#pragma once
/// \file
/// The transition model of chapter 5 of Bogert's dissertation: every applicable state-action has
/// one intended outcome psi(s, a) and a set xi^{s,a} of binary transition features, and the
/// probability of reaching the intended outcome is the product of the features' success
/// probabilities (Eq. 5.1):
///
///   T(s, a, psi(s, a)) = prod_{tau in xi^{s,a}} Pr(tau).
///
/// This header holds the mapping (a fixed-capacity container over a capacity-free base), the
/// observed success rates q^{psi(s,a)} counted from trajectories with hidden steps (section
/// 5.2.1), and the pooling of state-actions with identical feature sets into one constraint of
/// the maximum-entropy program (section 5.3).
///
/// Feature sets are bit masks: feature f is in the set iff bit f is set, so at most
/// `kMaxTransitionFeatures` = 64 features exist and two sets are identical iff their masks are.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// The largest number of transition features (the width of a feature mask).
inline constexpr int kMaxTransitionFeatures = 64;

/// A set of transition features as a bit mask.
using TransitionFeatureMask = std::uint64_t;

/// The mask with only feature f; f in [0, 64).
[[nodiscard]] constexpr TransitionFeatureMask FeatureBit(int feature) {
  return TransitionFeatureMask{1} << static_cast<unsigned>(feature);
}

/// How many features a mask holds.
[[nodiscard]] constexpr int FeatureCount(TransitionFeatureMask mask) { return __builtin_popcountll(mask); }

/// Capacity-free editor over caller-owned arrays: psi(s, a) and xi^{s,a} for S * A state-actions,
/// row-major by state like `MdpView`. A state-action whose intended outcome is `kHidden` has no
/// transition model (it is not applicable). Not copyable: it refers to its owner's arrays.
class TransitionFeatureStorage {
 public:
  TransitionFeatureStorage(const TransitionFeatureStorage&) = delete;
  TransitionFeatureStorage& operator=(const TransitionFeatureStorage&) = delete;

  /// Sets the run-time sizes and clears every state-action (no intended outcome, no features).
  /// Fails with kInvalidArgument if states or actions is not positive or features is not in
  /// [1, 64], kCapacityExceeded if S * A exceeds the arrays. O(S A).
  [[nodiscard]] Status Reset(std::int32_t states, std::int32_t actions, std::int32_t features) {
    if (states <= 0 || actions <= 0 || features <= 0 || features > kMaxTransitionFeatures) {
      return Status::kInvalidArgument;
    }
    const std::size_t rows = static_cast<std::size_t>(states) * static_cast<std::size_t>(actions);
    if (rows > intended_.size() || rows > uses_.size()) return Status::kCapacityExceeded;
    states_ = states;
    actions_ = actions;
    features_ = features;
    for (std::size_t r = 0; r < rows; ++r) {
      intended_[r] = kHidden;
      uses_[r] = 0;
    }
    return Status::kOk;
  }

  /// Sets psi(state, action) = next_state and xi^{state,action} = `uses`. Fails with
  /// kIndexOutOfRange if an index is out of range or `uses` names a feature >= features().
  /// An empty set is allowed: that state-action always reaches its intended outcome.
  [[nodiscard]] Status Set(std::int32_t state, std::int32_t action, std::int32_t next_state,
                           TransitionFeatureMask uses) {
    if (!InRange(state, states_) || !InRange(action, actions_) || !InRange(next_state, states_)) {
      return Status::kIndexOutOfRange;
    }
    if ((uses & ~AllFeatures()) != 0) return Status::kIndexOutOfRange;
    const std::size_t row = Row(state, action);
    intended_[row] = next_state;
    uses_[row] = uses;
    return Status::kOk;
  }

  /// As Set, with the feature set given as a list of indices.
  [[nodiscard]] Status Set(std::int32_t state, std::int32_t action, std::int32_t next_state,
                           std::span<const std::int32_t> uses) {
    TransitionFeatureMask mask = 0;
    for (const std::int32_t f : uses) {
      if (!InRange(f, features_)) return Status::kIndexOutOfRange;
      mask |= FeatureBit(f);
    }
    return Set(state, action, next_state, mask);
  }

  [[nodiscard]] std::int32_t num_states() const { return states_; }
  [[nodiscard]] std::int32_t num_actions() const { return actions_; }
  [[nodiscard]] std::int32_t num_features() const { return features_; }
  /// The mask of every feature in [0, features()).
  [[nodiscard]] TransitionFeatureMask AllFeatures() const {
    return features_ >= kMaxTransitionFeatures ? ~TransitionFeatureMask{0}
                                               : FeatureBit(features_) - 1;
  }
  /// psi(state, action), or kHidden if the state-action has no model. Indices must be in range.
  [[nodiscard]] std::int32_t Intended(std::int32_t state, std::int32_t action) const {
    return intended_[Row(state, action)];
  }
  /// xi^{state,action}. Indices must be in range.
  [[nodiscard]] TransitionFeatureMask Uses(std::int32_t state, std::int32_t action) const {
    return uses_[Row(state, action)];
  }
  [[nodiscard]] bool HasModel(std::int32_t state, std::int32_t action) const {
    return Intended(state, action) != kHidden;
  }

  /// T(s, a, psi(s, a)) = prod over xi^{s,a} of probabilities[f] (Eq. 5.1); 1 for an empty set.
  /// `probabilities` has features() entries. O(features).
  [[nodiscard]] double IntendedProbability(std::int32_t state, std::int32_t action,
                                           std::span<const double> probabilities) const {
    return MaskProduct(Uses(state, action), probabilities);
  }

  /// prod over the features in `mask` of probabilities[f].
  [[nodiscard]] static double MaskProduct(TransitionFeatureMask mask, std::span<const double> probabilities) {
    double p = 1.0;
    for (std::size_t f = 0; f < probabilities.size() && mask != 0; ++f) {
      if ((mask & FeatureBit(static_cast<int>(f))) != 0) p *= probabilities[f];
    }
    return p;
  }

  /// Checks the model against an MDP: the same state and action counts, and a model (psi) for
  /// exactly the state-actions with transitions (terminal states have none). Fails with
  /// kInvalidArgument on a size mismatch, kNotApplicable if a model is given for a state-action
  /// without transitions, kHiddenData if one with transitions has none. O(S A).
  [[nodiscard]] Status CheckAgainst(const MdpView& mdp) const {
    if (mdp.num_states() != states_ || mdp.num_actions() != actions_) return Status::kInvalidArgument;
    for (std::int32_t s = 0; s < states_; ++s) {
      for (std::int32_t a = 0; a < actions_; ++a) {
        const bool applicable = mdp.HasTransitions(s, a);
        if (!applicable && HasModel(s, a)) return Status::kNotApplicable;
        if (applicable && !HasModel(s, a)) return Status::kHiddenData;
      }
    }
    return Status::kOk;
  }

 protected:
  TransitionFeatureStorage() = default;
  ~TransitionFeatureStorage() = default;
  void Attach(std::span<std::int32_t> intended, std::span<TransitionFeatureMask> uses) {
    intended_ = intended;
    uses_ = uses;
    states_ = actions_ = features_ = 0;
  }

 private:
  static bool InRange(std::int32_t i, std::int32_t n) { return i >= 0 && i < n; }
  [[nodiscard]] std::size_t Row(std::int32_t s, std::int32_t a) const {
    return static_cast<std::size_t>(s) * static_cast<std::size_t>(actions_) + static_cast<std::size_t>(a);
  }

  std::span<std::int32_t> intended_{};
  std::span<TransitionFeatureMask> uses_{};
  std::int32_t states_ = 0;
  std::int32_t actions_ = 0;
  std::int32_t features_ = 0;
};

/// The transition-feature model for at most kMaxStates states and kMaxActions actions, in fixed
/// arrays (static memory on a microcontroller). Run-time sizes may be smaller.
template <int kMaxStates, int kMaxActions>
class TransitionFeatures : public TransitionFeatureStorage {
 public:
  static_assert(kMaxStates >= 1 && kMaxActions >= 1, "capacities must be positive");
  TransitionFeatures() { Attach(intended_, uses_); }

 private:
  static constexpr std::size_t kRows = static_cast<std::size_t>(kMaxStates) * kMaxActions;
  std::array<std::int32_t, kRows> intended_{};
  std::array<TransitionFeatureMask, kRows> uses_{};
};

/// One constraint of the maximum-entropy program (Eq. 5.2 after the pooling of section 5.3):
/// prod_{tau in features} Pr(tau) = q = successes / attempts, pooled over every observed
/// state-action whose feature set is `features`.
struct FeatureConstraint {
  TransitionFeatureMask features = 0;
  double successes = 0.0;  ///< observed transitions that reached psi(s, a)
  double attempts = 0.0;   ///< observed transitions of these state-actions

  /// The observed success rate q (0 when nothing was attempted).
  [[nodiscard]] double rate() const { return attempts > 0.0 ? successes / attempts : 0.0; }
};

/// Calls `visit(trajectory, s, a, s_next)` for every observed transition of every trajectory, in
/// trajectory and time order. An observed transition is a step t of a trajectory whose state
/// s_t AND action a_t are both observed, followed in the same trajectory by a step t + 1 whose
/// state s_{t+1} is observed (its action may be hidden), where (s_t, a_t) has a transition model.
/// Nothing else counts: a step with a hidden action is not counted even when the states around
/// it are seen, no transition is inferred across a hidden step, and the last step of a
/// trajectory has no outcome. Fails with kIndexOutOfRange on an index outside the model. O(steps).
template <class Visit>
[[nodiscard]] Status ForEachObservedTransition(const TransitionFeatureStorage& model,
                                               const TrajectoryStorage& trajectories, Visit&& visit) {
  for (std::int32_t i = 0; i < trajectories.size(); ++i) {
    const std::span<const Step> steps = trajectories.Trajectory(i);
    for (std::size_t t = 0; t + 1 < steps.size(); ++t) {
      const Step& x = steps[t];
      const std::int32_t next = steps[t + 1].state;
      if (!x.state_observed() || !x.action_observed() || next == kHidden) continue;
      if (x.state < 0 || x.state >= model.num_states() || x.action < 0 ||
          x.action >= model.num_actions() || next < 0 || next >= model.num_states()) {
        return Status::kIndexOutOfRange;
      }
      if (!model.HasModel(x.state, x.action)) continue;
      IRL_RETURN_IF_ERROR(visit(i, x.state, x.action, next));
    }
  }
  return Status::kOk;
}

/// Summary of the counting in `CountFeatureConstraints`.
struct ObservedTransitionCounts {
  std::int32_t transitions = 0;     ///< observed transitions (see ForEachObservedTransition)
  std::int32_t successes = 0;       ///< of which reached the intended outcome
  std::int32_t constraints = 0;     ///< distinct non-empty feature sets among them
  std::int32_t empty_feature_set = 0;  ///< transitions of state-actions with no features (skipped)
};

/// Counts the observed success rates q^{psi(s,a)} (section 5.2.1) and pools the state-actions
/// with identical feature sets into one constraint each (section 5.3): constraint n gets
/// attempts = number of observed transitions (s, a, s') whose xi^{s,a} is its feature set and
/// successes = how many of them had s' = psi(s, a). Transitions of state-actions with an empty
/// feature set say nothing about any feature and are skipped. Constraints appear in the order
/// their feature set is first observed; `out` receives them and `counts->constraints` their
/// number. Fails with kCapacityExceeded when there are more distinct feature sets than
/// out.size(), kIndexOutOfRange on a bad index. O(steps x constraints).
[[nodiscard]] inline Status CountFeatureConstraints(const TransitionFeatureStorage& model,
                                                    const TrajectoryStorage& trajectories,
                                                    std::span<FeatureConstraint> out,
                                                    ObservedTransitionCounts* counts) {
  ObservedTransitionCounts local;
  ObservedTransitionCounts& c = counts != nullptr ? *counts : local;
  c = ObservedTransitionCounts{};
  std::size_t used = 0;
  const Status status = ForEachObservedTransition(
      model, trajectories,
      [&](std::int32_t, std::int32_t s, std::int32_t a, std::int32_t next) -> Status {
        ++c.transitions;
        const bool success = next == model.Intended(s, a);
        if (success) ++c.successes;
        const TransitionFeatureMask mask = model.Uses(s, a);
        if (mask == 0) {
          ++c.empty_feature_set;
          return Status::kOk;
        }
        std::size_t n = 0;
        while (n < used && out[n].features != mask) ++n;
        if (n == used) {
          if (used == out.size()) return Status::kCapacityExceeded;
          out[used++] = FeatureConstraint{mask, 0.0, 0.0};
        }
        out[n].attempts += 1.0;
        if (success) out[n].successes += 1.0;
        return Status::kOk;
      });
  c.constraints = static_cast<std::int32_t>(used);
  return status;
}

/// Adds the pseudo-counts of a symmetric Beta(`pseudo_count`, `pseudo_count`) prior to every
/// constraint's observed rate: successes + pseudo_count and attempts + 2 pseudo_count, so that
/// the rate is the prior's posterior mean. A rate of 1 is then below 1, and no longer pins every
/// feature of its set at 1 whatever the other constraints say: with the dissertation's rates as
/// seen (pseudo_count 0, Eq. 5.3), three turns that all succeeded outweigh 77 forward moves of
/// which 8 failed (irl/domains/patrol_dynamics.hpp). Fails with kInvalidArgument
/// unless pseudo_count is finite and >= 0. O(constraints).
[[nodiscard]] inline Status AddRatePrior(std::span<FeatureConstraint> constraints, double pseudo_count) {
  if (!(pseudo_count >= 0.0) || !IsFinite(pseudo_count)) return Status::kInvalidArgument;
  for (FeatureConstraint& c : constraints) {
    c.successes += pseudo_count;
    c.attempts += 2.0 * pseudo_count;
  }
  return Status::kOk;
}

/// Checks constraints given to a solver: a non-empty mask within `features`, attempts > 0 and
/// finite, 0 <= successes <= attempts. Fails with kInvalidArgument (sizes, masks, attempts) or
/// kBadProbability (successes). O(constraints).
[[nodiscard]] inline Status ValidateFeatureConstraints(std::span<const FeatureConstraint> constraints,
                                                       std::int32_t features) {
  if (features <= 0 || features > kMaxTransitionFeatures) return Status::kInvalidArgument;
  const TransitionFeatureMask all =
      features >= kMaxTransitionFeatures ? ~TransitionFeatureMask{0} : FeatureBit(features) - 1;
  for (const FeatureConstraint& c : constraints) {
    if (c.features == 0 || (c.features & ~all) != 0) return Status::kInvalidArgument;
    if (!(c.attempts > 0.0) || !IsFinite(c.attempts)) return Status::kInvalidArgument;
    if (!(c.successes >= 0.0 && c.successes <= c.attempts)) return Status::kBadProbability;
  }
  return Status::kOk;
}

}  // namespace irl
