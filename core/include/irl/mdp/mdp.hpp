#pragma once
/// \file
/// The Markov decision process model: a sparse transition table with a compile-time bound on
/// successors per state-action, a dense state-action feature map, an initial distribution and a
/// discount (section 2.2 of Bogert's dissertation).
///
/// Layout. For a run-time size of S states, A actions and K = max successors, row r = s * A + a
/// holds K slots `next[r * K + k]`, `probability[r * K + k]`, of which the first
/// `successor_count[r]` are used; the rest point at s with probability 0, so kernels may sweep all
/// K slots without branching. `successor_count[r] == 0` means action a is not applicable in s.
/// A terminal state (SetTerminal) ends the episode after one step in it: each of its rows is a
/// single exit slot with probability 0, so every action is applicable there, Q = R, and no
/// value or visitation flows on, with no branch in the kernels.
/// Features are `features[r * F + f]`; the reward is R(s, a) = sum_f w_f phi_f(s, a).
///
/// `MdpView` is the read-only, capacity-free view every algorithm takes. `MdpStorage` edits the
/// arrays behind a view; `FixedMdp<...>` owns them as fixed-size arrays sized by template
/// parameters, for static memory on a microcontroller. The host layer has a vector-backed one.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/status.hpp"

namespace irl {

/// Marks a hidden (occluded) state or action, and "no action" in a policy.
inline constexpr std::int32_t kHidden = -1;

/// Tolerance on the sum of a probability row: within 1e-6 of 1 (docs/formats.md).
inline constexpr double kRowSumTolerance = 1e-6;

/// Run-time sizes of an MDP. `successors` is the slot count K per state-action.
struct MdpSizes {
  std::int32_t states = 0;
  std::int32_t actions = 0;
  std::int32_t successors = 0;
  std::int32_t features = 0;

  [[nodiscard]] constexpr std::size_t rows() const {
    return static_cast<std::size_t>(states) * static_cast<std::size_t>(actions);
  }
  [[nodiscard]] constexpr std::size_t slots() const { return rows() * static_cast<std::size_t>(successors); }
  [[nodiscard]] constexpr std::size_t feature_entries() const {
    return rows() * static_cast<std::size_t>(features);
  }
};

/// Read-only, non-owning view of an MDP. Cheap to copy.
struct MdpView {
  MdpSizes sizes{};
  double discount = 0.0;
  std::span<const std::int32_t> next{};
  std::span<const double> probability{};
  std::span<const std::uint8_t> successor_count{};
  std::span<const double> features{};
  std::span<const double> initial{};

  [[nodiscard]] std::int32_t num_states() const { return sizes.states; }
  [[nodiscard]] std::int32_t num_actions() const { return sizes.actions; }
  [[nodiscard]] std::int32_t num_features() const { return sizes.features; }
  [[nodiscard]] std::int32_t max_successors() const { return sizes.successors; }

  [[nodiscard]] std::size_t Row(std::int32_t state, std::int32_t action) const {
    return static_cast<std::size_t>(state) * static_cast<std::size_t>(sizes.actions) +
           static_cast<std::size_t>(action);
  }
  [[nodiscard]] bool IsApplicable(std::int32_t state, std::int32_t action) const {
    return successor_count[Row(state, action)] != 0;
  }
  [[nodiscard]] int SuccessorCount(std::int32_t state, std::int32_t action) const {
    return successor_count[Row(state, action)];
  }
  /// The k-th successor slot of (state, action); k < max_successors().
  [[nodiscard]] std::int32_t Next(std::int32_t state, std::int32_t action, int k) const {
    return next[Row(state, action) * static_cast<std::size_t>(sizes.successors) +
                static_cast<std::size_t>(k)];
  }
  [[nodiscard]] double Probability(std::int32_t state, std::int32_t action, int k) const {
    return probability[Row(state, action) * static_cast<std::size_t>(sizes.successors) +
                       static_cast<std::size_t>(k)];
  }
  /// T(s, a, s'): the sum over slots that lead to s'. O(K).
  [[nodiscard]] double Transition(std::int32_t state, std::int32_t action, std::int32_t next_state) const {
    double p = 0.0;
    for (int k = 0; k < SuccessorCount(state, action); ++k) {
      if (Next(state, action, k) == next_state) p += Probability(state, action, k);
    }
    return p;
  }
  [[nodiscard]] double Feature(std::int32_t state, std::int32_t action, std::int32_t feature) const {
    return features[Row(state, action) * static_cast<std::size_t>(sizes.features) +
                    static_cast<std::size_t>(feature)];
  }
  /// Whether (state, action) ends the episode: its row is a single exit slot of probability 0.
  [[nodiscard]] bool IsExit(std::int32_t state, std::int32_t action) const {
    return SuccessorCount(state, action) == 1 && Probability(state, action, 0) == 0.0;
  }
  /// Whether `state` is terminal (see the file comment). O(1).
  [[nodiscard]] bool IsTerminal(std::int32_t state) const { return IsExit(state, 0); }
  /// Whether (state, action) is applicable and leads somewhere: the state-actions whose
  /// transition function a learner of dynamics estimates.
  [[nodiscard]] bool HasTransitions(std::int32_t state, std::int32_t action) const {
    return IsApplicable(state, action) && !IsExit(state, action);
  }
};

/// Where validation found a problem: the status and the indices involved (-1 where none applies).
struct MdpDefect {
  Status status = Status::kOk;
  std::int32_t state = -1;
  std::int32_t action = -1;
  std::int32_t index = -1;  ///< successor slot, feature or next state, depending on the status
};

/// Checks a view: sizes agree with the spans, discount in [0, 1], probabilities finite and in
/// [0, 1], each applicable row sums to 1 within 1e-6, successor indices in range, every state has
/// an applicable action, features finite, the initial distribution non-negative and summing to 1
/// within 1e-6. A terminal state's rows must all be exit rows: a state with some exit rows and
/// some other rows fails with kRowNotNormalised at its first other row. Returns kOk or the first
/// defect's status; fills `defect` if given. O(S A (K + F)).
[[nodiscard]] inline Status ValidateMdp(const MdpView& mdp, MdpDefect* defect = nullptr) {
  MdpDefect local;
  MdpDefect& d = defect != nullptr ? *defect : local;
  d = MdpDefect{};
  auto fail = [&d](Status s, std::int32_t state, std::int32_t action, std::int32_t index) {
    d = MdpDefect{s, state, action, index};
    return s;
  };
  const MdpSizes& z = mdp.sizes;
  if (z.states <= 0 || z.actions <= 0 || z.successors <= 0 || z.features < 0 ||
      z.successors > 255) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  if (mdp.next.size() < z.slots() || mdp.probability.size() < z.slots() ||
      mdp.successor_count.size() < z.rows() || mdp.features.size() < z.feature_entries() ||
      mdp.initial.size() < static_cast<std::size_t>(z.states)) {
    return fail(Status::kCapacityExceeded, -1, -1, -1);
  }
  if (!(mdp.discount >= 0.0 && mdp.discount <= 1.0)) {
    return fail(Status::kInvalidArgument, -1, -1, -1);
  }
  for (std::int32_t s = 0; s < z.states; ++s) {
    bool any = false;
    const bool terminal = mdp.IsTerminal(s);
    for (std::int32_t a = 0; a < z.actions; ++a) {
      const int count = mdp.SuccessorCount(s, a);
      if (count > z.successors) return fail(Status::kTooManySuccessors, s, a, count);
      if (terminal != (count == 1 && mdp.Probability(s, a, 0) == 0.0)) {
        return fail(Status::kRowNotNormalised, s, a, -1);
      }
      if (count == 0) continue;
      any = true;
      double sum = 0.0;
      for (int k = 0; k < count; ++k) {
        const std::int32_t n = mdp.Next(s, a, k);
        const double p = mdp.Probability(s, a, k);
        if (n < 0 || n >= z.states) return fail(Status::kIndexOutOfRange, s, a, n);
        if (!(p >= 0.0 && p <= 1.0)) return fail(Status::kBadProbability, s, a, k);
        sum += p;
      }
      if (!terminal && Abs(sum - 1.0) > kRowSumTolerance) return fail(Status::kRowNotNormalised, s, a, -1);
      for (std::int32_t f = 0; f < z.features; ++f) {
        if (!IsFinite(mdp.Feature(s, a, f))) return fail(Status::kNumericalFailure, s, a, f);
      }
    }
    if (!any) return fail(Status::kNoApplicableAction, s, -1, -1);
  }
  double total = 0.0;
  for (std::int32_t s = 0; s < z.states; ++s) {
    const double p = mdp.initial[static_cast<std::size_t>(s)];
    if (!(p >= 0.0 && p <= 1.0)) return fail(Status::kBadProbability, s, -1, -1);
    total += p;
  }
  if (Abs(total - 1.0) > kRowSumTolerance) return fail(Status::kRowNotNormalised, -1, -1, -1);
  return Status::kOk;
}

/// Capacity-free editor over caller-owned arrays; the base of every MDP container.
/// Not copyable: it refers to its owner's arrays.
class MdpStorage {
 public:
  MdpStorage(const MdpStorage&) = delete;
  MdpStorage& operator=(const MdpStorage&) = delete;

  /// Sets the run-time sizes and clears the model: no transitions (no action applicable),
  /// zero features, uniform initial distribution, discount 0. Fails with kCapacityExceeded if
  /// the sizes exceed the arrays, kInvalidArgument if a size is not positive (features may be 0).
  [[nodiscard]] Status Reset(const MdpSizes& sizes, double discount) {
    if (sizes.states <= 0 || sizes.actions <= 0 || sizes.successors <= 0 || sizes.features < 0 ||
        sizes.successors > 255 || !(discount >= 0.0 && discount <= 1.0)) {
      return Status::kInvalidArgument;
    }
    if (sizes.slots() > next_.size() || sizes.rows() > count_.size() ||
        sizes.feature_entries() > features_.size() ||
        static_cast<std::size_t>(sizes.states) > initial_.size()) {
      return Status::kCapacityExceeded;
    }
    sizes_ = sizes;
    discount_ = discount;
    for (std::int32_t s = 0; s < sizes.states; ++s) {
      for (std::int32_t a = 0; a < sizes.actions; ++a) {
        const std::size_t row = view().Row(s, a);
        count_[row] = 0;
        for (std::int32_t k = 0; k < sizes.successors; ++k) {
          const std::size_t slot = row * static_cast<std::size_t>(sizes.successors) +
                                   static_cast<std::size_t>(k);
          next_[slot] = s;
          probability_[slot] = 0.0;
        }
      }
      initial_[static_cast<std::size_t>(s)] = 1.0 / static_cast<double>(sizes.states);
    }
    for (std::size_t i = 0; i < sizes.feature_entries(); ++i) features_[i] = 0.0;
    return Status::kOk;
  }

  /// Adds T(state, action, next_state) = probability, making the action applicable. A repeated
  /// next_state adds to the existing slot. Fails with kIndexOutOfRange, kBadProbability, or
  /// kTooManySuccessors when the row has no free slot. (A transition added to a terminal state
  /// makes its rows inconsistent, which ValidateMdp reports.)
  [[nodiscard]] Status AddTransition(std::int32_t state, std::int32_t action, std::int32_t next_state,
                                     double probability) {
    if (!InRange(state, sizes_.states) || !InRange(action, sizes_.actions) ||
        !InRange(next_state, sizes_.states)) {
      return Status::kIndexOutOfRange;
    }
    if (!(probability >= 0.0 && probability <= 1.0)) return Status::kBadProbability;
    const std::size_t row = view().Row(state, action);
    const std::size_t base = row * static_cast<std::size_t>(sizes_.successors);
    const int count = count_[row];
    for (int k = 0; k < count; ++k) {
      if (next_[base + static_cast<std::size_t>(k)] == next_state) {
        probability_[base + static_cast<std::size_t>(k)] += probability;
        return Status::kOk;
      }
    }
    if (count >= sizes_.successors) return Status::kTooManySuccessors;
    next_[base + static_cast<std::size_t>(count)] = next_state;
    probability_[base + static_cast<std::size_t>(count)] = probability;
    count_[row] = static_cast<std::uint8_t>(count + 1);
    return Status::kOk;
  }

  /// Makes `state` terminal: every action becomes applicable with one exit slot (see the file
  /// comment). Fails with kIndexOutOfRange, or kInvalidArgument if the state already has
  /// transitions. O(A).
  [[nodiscard]] Status SetTerminal(std::int32_t state) {
    if (!InRange(state, sizes_.states)) return Status::kIndexOutOfRange;
    const std::size_t first = view().Row(state, 0);
    for (std::size_t row = first; row < first + static_cast<std::size_t>(sizes_.actions); ++row) {
      if (count_[row] != 0 && !view().IsTerminal(state)) return Status::kInvalidArgument;
    }
    for (std::size_t row = first; row < first + static_cast<std::size_t>(sizes_.actions); ++row) {
      const std::size_t slot = row * static_cast<std::size_t>(sizes_.successors);
      next_[slot] = state;
      probability_[slot] = 0.0;
      count_[row] = 1;
    }
    return Status::kOk;
  }

  /// Sets phi_feature(state, action) = value.
  [[nodiscard]] Status SetFeature(std::int32_t state, std::int32_t action, std::int32_t feature,
                                  double value) {
    if (!InRange(state, sizes_.states) || !InRange(action, sizes_.actions) ||
        !InRange(feature, sizes_.features)) {
      return Status::kIndexOutOfRange;
    }
    if (!IsFinite(value)) return Status::kNumericalFailure;
    features_[view().Row(state, action) * static_cast<std::size_t>(sizes_.features) +
              static_cast<std::size_t>(feature)] = value;
    return Status::kOk;
  }

  /// Sets the initial distribution (size = states); it is checked by ValidateMdp.
  [[nodiscard]] Status SetInitial(std::span<const double> initial) {
    if (initial.size() != static_cast<std::size_t>(sizes_.states)) return Status::kInvalidArgument;
    for (std::size_t s = 0; s < initial.size(); ++s) initial_[s] = initial[s];
    return Status::kOk;
  }

  [[nodiscard]] Status SetDiscount(double discount) {
    if (!(discount >= 0.0 && discount <= 1.0)) return Status::kInvalidArgument;
    discount_ = discount;
    return Status::kOk;
  }

  [[nodiscard]] MdpView view() const {
    return MdpView{sizes_,
                   discount_,
                   {next_.data(), sizes_.slots()},
                   {probability_.data(), sizes_.slots()},
                   {count_.data(), sizes_.rows()},
                   {features_.data(), sizes_.feature_entries()},
                   {initial_.data(), static_cast<std::size_t>(sizes_.states)}};
  }
  [[nodiscard]] const MdpSizes& sizes() const { return sizes_; }

 protected:
  MdpStorage() = default;
  ~MdpStorage() = default;

  /// Points the editor at its owner's arrays (called by the owner's constructor).
  void Attach(std::span<std::int32_t> next, std::span<double> probability,
              std::span<std::uint8_t> count, std::span<double> features, std::span<double> initial) {
    next_ = next;
    probability_ = probability;
    count_ = count;
    features_ = features;
    initial_ = initial;
    sizes_ = MdpSizes{};
  }

 private:
  static bool InRange(std::int32_t i, std::int32_t n) { return i >= 0 && i < n; }

  std::span<std::int32_t> next_{};
  std::span<double> probability_{};
  std::span<std::uint8_t> count_{};
  std::span<double> features_{};
  std::span<double> initial_{};
  MdpSizes sizes_{};
  double discount_ = 0.0;
};

/// An MDP whose arrays are sized at compile time: at most kMaxStates states, kMaxActions actions,
/// kMaxSuccessors successors per state-action and kMaxFeatures features. Run-time sizes may be
/// smaller, so one instantiation serves several maps. Holds no pointer to the heap.
template <int kMaxStates, int kMaxActions, int kMaxSuccessors, int kMaxFeatures>
class FixedMdp : public MdpStorage {
 public:
  static_assert(kMaxStates >= 1, "an MDP needs at least one state");
  static_assert(kMaxActions >= 1, "an MDP needs at least one action");
  static_assert(kMaxSuccessors >= 1 && kMaxSuccessors <= 255,
                "successors per state-action must be between 1 and 255");
  static_assert(kMaxFeatures >= 0, "the feature count cannot be negative");

  static constexpr int kStates = kMaxStates;
  static constexpr int kActions = kMaxActions;
  static constexpr int kSuccessors = kMaxSuccessors;
  static constexpr int kFeatures = kMaxFeatures;

  FixedMdp() { Attach(next_, probability_, count_, features_, initial_); }

 private:
  static constexpr std::size_t kRows = static_cast<std::size_t>(kMaxStates) * kMaxActions;
  std::array<std::int32_t, kRows * kMaxSuccessors> next_{};
  std::array<double, kRows * kMaxSuccessors> probability_{};
  std::array<std::uint8_t, kRows> count_{};
  std::array<double, kRows * (kMaxFeatures > 0 ? kMaxFeatures : 1)> features_{};
  std::array<double, kMaxStates> initial_{};
};

/// R(s, a) = sum_f weights[f] phi_f(s, a) for every state-action (Section 2.3.1); `reward` has
/// S * A entries, row-major by state. Fails with kInvalidArgument on a size mismatch, or
/// kNumericalFailure on a non-finite weight. O(S A F).
[[nodiscard]] inline Status ComputeReward(const MdpView& mdp, std::span<const double> weights,
                                          std::span<double> reward) {
  if (weights.size() != static_cast<std::size_t>(mdp.num_features()) ||
      reward.size() != mdp.sizes.rows()) {
    return Status::kInvalidArgument;
  }
  for (const double w : weights) {
    if (!IsFinite(w)) return Status::kNumericalFailure;
  }
  const auto features = static_cast<std::size_t>(mdp.num_features());
  for (std::size_t row = 0; row < mdp.sizes.rows(); ++row) {
    double r = 0.0;
    for (std::size_t f = 0; f < features; ++f) r += weights[f] * mdp.features[row * features + f];
    reward[row] = r;
  }
  return Status::kOk;
}

}  // namespace irl
