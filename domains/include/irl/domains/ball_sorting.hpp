#pragma once
/// \file
/// The ball-sorting task of section 4.4.1 and appendix A.1.1 (R7, Tables 4.1, A.1, A.2): a human
/// sorts 24 balls, 6 of each of 4 types, into two bins while a motion-capture system tracks the
/// hand; two types are soft clay that must be handled gently, two are hard. The force of a grab
/// or a release is never observed, only how long the action took, so the learner sees every
/// state but not the grab and release actions. A robot arm then sorts with the learned reward.
///
/// This header holds the human's (expert's) MDP, the robot's MDP, a seeded generator of human
/// demonstrations from a human model (no recorded data exists), and the task score of Table 4.1.
///
/// Ball types, indexed 0 to 3 in the order of Tables A.1 and A.2 (types 1 to 4 there):
/// 0 hard black -> bin 1, 1 soft red -> bin 1, 2 hard white -> bin 2, 3 soft green -> bin 2;
/// the weights of the occlusion-free control in Table A.1 (phi_1, phi_2, phi_7, phi_8 for the
/// bins, phi_10 and phi_12 for gentle handling) say the same.
///
/// Expert MDP, state count. The appendix's factors are location {on table, centre area, bin 1,
/// bin 2} x ball type {1..4} x holding {yes, no} x time for previous action (12 bins), and
/// 4 x 4 x 2 x 12 = 384, the appendix's total: every combination is a state, including the few no
/// demonstration reaches. The one discrepancy is in the time bins: section 4.4.1 lists 13 labels
/// ("less than 0.3 s, 0.3 s, 0.4 s, ..., 1.3 s, greater than 1.3 s") but says 12 segments, and the
/// appendix lists 12 (it has no 0.3 s). We keep 12 by merging "less than 0.3 s" and "0.3 s": bin 0
/// is every time below 0.35 s, bin k = 1..10 is [0.25 + 0.1 k, 0.35 + 0.1 k) s (label
/// 0.3 + 0.1 k s), bin 11 is 1.35 s and more.
///
/// Expert MDP, actions and their applicability (the appendix's, where section 4.4.1 differs):
/// grab firm and grab soft on the table with no ball held, setting holding; move to centre on the
/// table holding a ball; move to bin 1 or bin 2 from the centre holding a ball; release firm and
/// release soft at a bin holding a ball, clearing holding. Holding no ball at a bin is terminal
/// (absorbing); so is holding no ball in the centre, which no demonstration reaches. An absorbing
/// state needs one applicable action to stay in it: the move that names its own location (move to
/// bin k at bin k, move to centre in the centre), so a recorded trajectory can end in it with an
/// observed action that carries no information.
///
/// Expert MDP, transitions. Location, ball type and holding change deterministically (the
/// appendix); the time bin of the next state is drawn from the action's duration distribution,
/// P(bin | action). Section 4.4.1 instead says the intended outcome happens with 0.9 and the rest
/// goes to the other actions; `intended_probability` gives that reading: the remaining mass is
/// spread evenly over the other applicable actions, each contributing its own outcome and its own
/// duration distribution (as if that action had been carried out). It only changes the bin chosen
/// from the centre, since the two grabs and the two releases share their outcome.
///
/// Expert MDP, features (12): phi_{4(k-1)+x}(s, a) = 1 for moving a held ball of type x from the
/// centre to bin k (k = 1, 2), the step that decides where the ball is released; phi_{8+x}(s, a)
/// = 1 for a soft grab or a soft release of a ball of type x. The appendix names the bin features
/// "release ball type X in bin k", but the releases are hidden and removed from MaxEnt IRL's
/// trajectories, and Table A.1 still shows MaxEnt learning the bins (phi_1, phi_2, phi_7, phi_8
/// positive) while never learning gentle handling: the bin features must have been visible. On
/// the move they are, and a release then always follows at that bin, so the optimal behaviour
/// under the true weights is the same either way.
///
/// Robot MDP (appendix A.1.1): 16 states, ball type x at the sorting location, at bin 1, at
/// bin 2, or dropped (the last three absorbing); 4 actions, sort to bin 1 or 2, firmly or softly.
/// A soft sort succeeds with 0.83 and a firm one with 0.89 (the appendix; section 4.4.1 gives 0.9
/// and 0.99 for the same idea); a failure drops the ball. Features 1-12 are the expert's, feature
/// 13 marks the dropped ball (weight 0). A sort's bin feature is the expected value of the
/// feature on arrival, phi = P(success): the ball reaches the bin only if it is not dropped, which
/// is what makes the robot prefer the surer firm grip unless gentle handling is rewarded; the
/// dropped feature is likewise 1 - P(success), and the gentle feature is 1 for a soft sort.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

// ---------------------------------------------------------------------------------------------
// Shared vocabulary
// ---------------------------------------------------------------------------------------------

/// Ball types: two hard, two soft.
inline constexpr std::int32_t kBallTypes = 4;
inline constexpr std::int32_t kBallsPerType = 6;  ///< 24 balls in all, as in the experiment
/// Bins of the "time for previous action" factor.
inline constexpr std::int32_t kBallSortingTimeBins = 12;

/// True for the soft clay balls (types 1 and 3 here; "soft and red", "soft and green").
[[nodiscard]] constexpr bool IsSoftBall(std::int32_t type) { return type == 1 || type == 3; }
/// The bin (1 or 2) a ball type belongs in.
[[nodiscard]] constexpr std::int32_t CorrectBin(std::int32_t type) { return type < 2 ? 1 : 2; }

/// Features of the expert MDP (bins 1 and 2 per type, gentle handling per type).
inline constexpr std::int32_t kBallSortingExpertFeatures = 12;
/// Features of the robot MDP: the expert's 12 and the dropped ball.
inline constexpr std::int32_t kBallSortingRobotFeatures = 13;
/// The robot's feature 13 (index 12): the ball was dropped.
inline constexpr std::int32_t kBallSortingDroppedFeature = 12;

/// Feature index of "release ball type `type` in bin `bin`" (bin 1 or 2): phi_1..phi_8.
[[nodiscard]] constexpr std::int32_t BallSortingBinFeature(std::int32_t bin, std::int32_t type) {
  return (bin - 1) * kBallTypes + type;
}
/// Feature index of "handle ball type `type` gently": phi_9..phi_12.
[[nodiscard]] constexpr std::int32_t BallSortingGentleFeature(std::int32_t type) {
  return 2 * kBallTypes + type;
}

/// The human's true reward weights: 1 for releasing a ball in its own bin, 0 in the other bin,
/// 0.5 for handling a soft ball gently, and -0.1 for handling a hard ball gently. The first three
/// have the shape of Table A.1's occlusion-free control (its gentle weights are 0.5); the small
/// negative weight makes the firm grip strictly preferred for hard balls (gentle handling is
/// slower and buys nothing there) instead of a tie, so the human model's firm handling of hard
/// balls is the unique optimum.
inline constexpr std::array<double, kBallSortingExpertFeatures> kBallSortingTrueWeights = {
    1.0, 1.0, 0.0, 0.0,    // release type 0..3 in bin 1
    0.0, 0.0, 1.0, 1.0,    // release type 0..3 in bin 2
    -0.1, 0.5, -0.1, 0.5,  // handle type 0..3 gently
};

/// Copies expert weights (12) into robot weights (13), the dropped-ball weight last (the
/// appendix gives it weight 0): how a learned reward is transferred to the robot. Fails with
/// kInvalidArgument on other sizes.
[[nodiscard]] inline Status BallSortingRobotWeights(std::span<const double> expert_weights,
                                                    std::span<double> robot_weights,
                                                    double dropped_weight = 0.0) {
  if (expert_weights.size() != static_cast<std::size_t>(kBallSortingExpertFeatures) ||
      robot_weights.size() != static_cast<std::size_t>(kBallSortingRobotFeatures)) {
    return Status::kInvalidArgument;
  }
  for (std::size_t f = 0; f < expert_weights.size(); ++f) robot_weights[f] = expert_weights[f];
  robot_weights[static_cast<std::size_t>(kBallSortingDroppedFeature)] = dropped_weight;
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
// Time for previous action
// ---------------------------------------------------------------------------------------------

/// Lower edge of bin 1 (everything below is bin 0) and the width of bins 1..10, in seconds.
inline constexpr double kBallSortingFirstEdgeSeconds = 0.35;
inline constexpr double kBallSortingBinWidthSeconds = 0.1;

/// The time bin of a duration in seconds (see the file comment). O(1).
[[nodiscard]] constexpr std::int32_t BallSortingTimeBin(double seconds) {
  std::int32_t bin = 0;
  for (std::int32_t k = 0; k + 1 < kBallSortingTimeBins; ++k) {
    if (seconds >= kBallSortingFirstEdgeSeconds + kBallSortingBinWidthSeconds * k) bin = k + 1;
  }
  return bin;
}

/// The label of a bin in seconds, 0.3 + 0.1 bin: 0.3 for bin 0 (0.3 s or less) and 1.4 for
/// bin 11 (more than 1.3 s). Used to report mean durations.
[[nodiscard]] constexpr double BallSortingTimeBinLabel(std::int32_t bin) {
  return 0.3 + kBallSortingBinWidthSeconds * bin;
}

/// A duration distribution: a normal distribution in seconds, discretised into the 12 bins.
struct ActionDuration {
  double mean_seconds = 0.0;
  double sd_seconds = 0.1;
};

/// The human model's durations. No recorded data exists, so these are chosen to have the two
/// properties the dissertation reports ("soft grabs and places are slightly slower on average but
/// overlap significantly with hard ones"; release firm "on average is faster than grab soft") and
/// to lie inside the range the bins resolve (0.3 to 1.3 s):
///  - soft is 0.2 s (two bins) slower than firm for both grabs and releases, about one standard
///    deviation, so the two distributions overlap heavily (the overlap coefficient of two normals
///    one sd apart is 2 Phi(-1/2) = 0.62; the binned distributions here overlap by 0.60 for the
///    grabs and 0.55 for the releases) and one time bin cannot tell a soft action from a firm one:
///    the best guess from a single bin is wrong 30 % (grabs) and 27 % (releases) of the time;
///  - grabs (0.6 and 0.8 s) are slower than releases (0.5 and 0.7 s): closing a hand on a ball is
///    slower than opening it over a bin;
///  - the moves take 0.9 s (table to centre) and 1.0 s (centre to a bin), of the order of a
///    reach across a table, with the same spread; their durations carry no information.
struct HumanTimeModel {
  ActionDuration grab_firm{0.60, 0.18};
  ActionDuration grab_soft{0.80, 0.20};
  ActionDuration move_to_center{0.90, 0.20};
  ActionDuration move_to_bin{1.00, 0.20};
  ActionDuration release_firm{0.50, 0.15};
  ActionDuration release_soft{0.70, 0.18};

  /// kOk iff every mean is finite and every standard deviation positive and finite.
  [[nodiscard]] Status Validate() const {
    const ActionDuration all[] = {grab_firm, grab_soft, move_to_center, move_to_bin, release_firm,
                                  release_soft};
    for (const ActionDuration& d : all) {
      if (!IsFinite(d.mean_seconds) || !IsFinite(d.sd_seconds) || !(d.sd_seconds > 0.0)) {
        return Status::kInvalidOptions;
      }
    }
    return Status::kOk;
  }
};

// ---------------------------------------------------------------------------------------------
// Expert (human) MDP
// ---------------------------------------------------------------------------------------------

/// Where the human's hand is.
enum class HandLocation : std::int32_t { kOnTable = 0, kCenter = 1, kBin1 = 2, kBin2 = 3 };
/// Values of the location factor.
inline constexpr std::int32_t kHandLocations = 4;

/// The human's actions, in MDP action order (the appendix's order).
enum class SortingAction : std::int32_t {
  kGrabFirm = 0,
  kGrabSoft = 1,
  kMoveToCenter = 2,
  kMoveToBin1 = 3,
  kMoveToBin2 = 4,
  kReleaseFirm = 5,
  kReleaseSoft = 6,
};
/// Actions of the expert MDP.
inline constexpr std::int32_t kBallSortingExpertActions = 7;

/// States of the expert MDP: 4 locations x 4 types x 2 (holding) x 12 time bins.
inline constexpr std::int32_t kBallSortingExpertStates =
    kHandLocations * kBallTypes * 2 * kBallSortingTimeBins;
static_assert(kBallSortingExpertStates == 384, "the appendix's 384 states are the full product");

/// Successor slots: 12 time bins for each of at most two distinct outcomes (from the centre).
inline constexpr std::int32_t kBallSortingExpertSuccessors = 2 * kBallSortingTimeBins;

/// P(time bin | action): one row of 12 probabilities per expert action.
struct BallSortingTimeTable {
  std::array<std::array<double, kBallSortingTimeBins>, kBallSortingExpertActions> probability{};

  [[nodiscard]] std::span<const double> Row(SortingAction action) const {
    return probability[static_cast<std::size_t>(action)];
  }
  /// Mean duration of an action in seconds, from the bin labels.
  [[nodiscard]] double MeanSeconds(SortingAction action) const {
    double mean = 0.0;
    const std::span<const double> row = Row(action);
    for (std::int32_t b = 0; b < kBallSortingTimeBins; ++b) {
      mean += row[static_cast<std::size_t>(b)] * BallSortingTimeBinLabel(b);
    }
    return mean;
  }
  /// Overlap coefficient sum_b min(P(b | first), P(b | second)), in [0, 1].
  [[nodiscard]] double Overlap(SortingAction first, SortingAction second) const {
    double overlap = 0.0;
    for (std::size_t b = 0; b < static_cast<std::size_t>(kBallSortingTimeBins); ++b) {
      const double p = Row(first)[b];
      const double q = Row(second)[b];
      overlap += p < q ? p : q;
    }
    return overlap;
  }
};

/// The human's MDP: its duration model and its true reward.
struct BallSortingExpertOptions {
  HumanTimeModel time{};
  /// Chance that the intended outcome happens: 1 as in the appendix, 0.9 for section 4.4.1.
  double intended_probability = 1.0;
  double discount = 0.9;
  std::array<double, kBallSortingExpertFeatures> true_weights = kBallSortingTrueWeights;

  /// kOk iff the time model is valid, intended_probability in [0, 1], discount in [0, 1) and the
  /// weights finite; else kInvalidOptions.
  [[nodiscard]] Status Validate() const {
    IRL_RETURN_IF_ERROR(time.Validate());
    bool ok = intended_probability >= 0.0 && intended_probability <= 1.0 && discount >= 0.0 &&
              discount < 1.0;
    for (const double w : true_weights) ok = ok && IsFinite(w);
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
  /// Run-time sizes: 12 successor slots when transitions are deterministic but for the time
  /// bin, 24 otherwise.
  [[nodiscard]] MdpSizes sizes() const {
    return MdpSizes{kBallSortingExpertStates, kBallSortingExpertActions,
                    intended_probability < 1.0 ? kBallSortingExpertSuccessors : kBallSortingTimeBins,
                    kBallSortingExpertFeatures};
  }
};

/// FixedMdp that holds the expert MDP (about 0.8 MB: keep it in static memory or on the heap).
using BallSortingExpertMdp = FixedMdp<kBallSortingExpertStates, kBallSortingExpertActions,
                                      kBallSortingExpertSuccessors, kBallSortingExpertFeatures>;

/// One expert state by its factors.
struct BallSortingExpertState {
  HandLocation location = HandLocation::kOnTable;
  std::int32_t ball_type = 0;  ///< 0..3
  bool holding = false;
  std::int32_t time_bin = 0;   ///< 0..11
  friend constexpr bool operator==(const BallSortingExpertState&, const BallSortingExpertState&) = default;
};

/// State index ((location * 4 + type) * 2 + holding) * 12 + time_bin, or kHidden if a factor is
/// out of range. O(1).
[[nodiscard]] constexpr std::int32_t BallSortingExpertStateIndex(const BallSortingExpertState& x) {
  const auto location = static_cast<std::int32_t>(x.location);
  if (location < 0 || location >= kHandLocations || x.ball_type < 0 || x.ball_type >= kBallTypes ||
      x.time_bin < 0 || x.time_bin >= kBallSortingTimeBins) {
    return kHidden;
  }
  return ((location * kBallTypes + x.ball_type) * 2 + (x.holding ? 1 : 0)) * kBallSortingTimeBins +
         x.time_bin;
}

/// The factors of a state index in [0, 384); other indices give the default state. O(1).
[[nodiscard]] constexpr BallSortingExpertState DecodeBallSortingExpertState(std::int32_t state) {
  if (state < 0 || state >= kBallSortingExpertStates) return BallSortingExpertState{};
  BallSortingExpertState x;
  x.time_bin = state % kBallSortingTimeBins;
  std::int32_t rest = state / kBallSortingTimeBins;
  x.holding = rest % 2 == 1;
  rest /= 2;
  x.ball_type = rest % kBallTypes;
  x.location = static_cast<HandLocation>(rest / kBallTypes);
  return x;
}

/// True for the absorbing states: no ball held at a bin (terminal) or in the centre. O(1).
[[nodiscard]] constexpr bool IsBallSortingExpertAbsorbing(const BallSortingExpertState& x) {
  return !x.holding && x.location != HandLocation::kOnTable;
}

/// The action that keeps an absorbing state where it is: the move that names its location.
[[nodiscard]] constexpr SortingAction BallSortingStayAction(HandLocation location) {
  return location == HandLocation::kBin1   ? SortingAction::kMoveToBin1
         : location == HandLocation::kBin2 ? SortingAction::kMoveToBin2
                                           : SortingAction::kMoveToCenter;
}

/// True iff `action` is applicable in `x` (see the file comment). O(1).
[[nodiscard]] constexpr bool IsBallSortingExpertActionApplicable(const BallSortingExpertState& x,
                                                                 SortingAction action) {
  if (IsBallSortingExpertAbsorbing(x)) return action == BallSortingStayAction(x.location);
  switch (action) {
    case SortingAction::kGrabFirm:
    case SortingAction::kGrabSoft: return x.location == HandLocation::kOnTable && !x.holding;
    case SortingAction::kMoveToCenter: return x.location == HandLocation::kOnTable && x.holding;
    case SortingAction::kMoveToBin1:
    case SortingAction::kMoveToBin2: return x.location == HandLocation::kCenter && x.holding;
    case SortingAction::kReleaseFirm:
    case SortingAction::kReleaseSoft:
      return (x.location == HandLocation::kBin1 || x.location == HandLocation::kBin2) && x.holding;
  }
  return false;
}

/// The state an applicable, non-staying action leads to, with the time bin `time_bin`.
[[nodiscard]] constexpr BallSortingExpertState BallSortingExpertOutcome(const BallSortingExpertState& x,
                                                                        SortingAction action,
                                                                        std::int32_t time_bin) {
  BallSortingExpertState next = x;
  next.time_bin = time_bin;
  switch (action) {
    case SortingAction::kGrabFirm:
    case SortingAction::kGrabSoft: next.holding = true; break;
    case SortingAction::kMoveToCenter: next.location = HandLocation::kCenter; break;
    case SortingAction::kMoveToBin1: next.location = HandLocation::kBin1; break;
    case SortingAction::kMoveToBin2: next.location = HandLocation::kBin2; break;
    case SortingAction::kReleaseFirm:
    case SortingAction::kReleaseSoft: next.holding = false; break;
  }
  return next;
}

/// What the human model does in a state: grab (softly iff the ball is soft), move to the
/// centre, move to the ball's bin, release (softly iff soft), and stay once done. O(1).
[[nodiscard]] constexpr SortingAction HumanSortingAction(const BallSortingExpertState& x) {
  if (IsBallSortingExpertAbsorbing(x)) return BallSortingStayAction(x.location);
  const bool soft = IsSoftBall(x.ball_type);
  switch (x.location) {
    case HandLocation::kOnTable:
      if (!x.holding) return soft ? SortingAction::kGrabSoft : SortingAction::kGrabFirm;
      return SortingAction::kMoveToCenter;
    case HandLocation::kCenter:
      return CorrectBin(x.ball_type) == 1 ? SortingAction::kMoveToBin1 : SortingAction::kMoveToBin2;
    case HandLocation::kBin1:
    case HandLocation::kBin2: break;
  }
  return soft ? SortingAction::kReleaseSoft : SortingAction::kReleaseFirm;
}

/// True for the actions the observer cannot see: the grabs and the releases.
[[nodiscard]] constexpr bool IsHiddenSortingAction(SortingAction action) {
  return action == SortingAction::kGrabFirm || action == SortingAction::kGrabSoft ||
         action == SortingAction::kReleaseFirm || action == SortingAction::kReleaseSoft;
}

namespace detail {

/// Integral of exp(-(t - mean)^2 / (2 sd^2)) over [lo, hi] clipped to mean +- 10 sd, by
/// composite Simpson's rule with 64 panels (unnormalised; the caller normalises).
inline double GaussianMass(double mean, double sd, double lo, double hi) {
  const double lowest = mean - 10.0 * sd;
  const double highest = mean + 10.0 * sd;
  lo = lo < lowest ? lowest : lo;
  hi = hi > highest ? highest : hi;
  if (!(hi > lo)) return 0.0;
  constexpr int kPanels = 64;
  const double h = (hi - lo) / kPanels;
  const double scale = -1.0 / (2.0 * sd * sd);
  double sum = 0.0;
  for (int i = 0; i <= kPanels; ++i) {
    const double t = lo + h * i;
    const double weight = (i == 0 || i == kPanels) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += weight * Exp(scale * (t - mean) * (t - mean));
  }
  return sum * h / 3.0;
}

inline void DiscretiseDuration(const ActionDuration& d, std::span<double> row) {
  double total = 0.0;
  for (std::int32_t b = 0; b < kBallSortingTimeBins; ++b) {
    const double lo = b == 0 ? d.mean_seconds - 10.0 * d.sd_seconds
                             : kBallSortingFirstEdgeSeconds + kBallSortingBinWidthSeconds * (b - 1);
    const double hi = b + 1 == kBallSortingTimeBins
                          ? d.mean_seconds + 10.0 * d.sd_seconds
                          : kBallSortingFirstEdgeSeconds + kBallSortingBinWidthSeconds * b;
    row[static_cast<std::size_t>(b)] = GaussianMass(d.mean_seconds, d.sd_seconds, lo, hi);
    total += row[static_cast<std::size_t>(b)];
  }
  for (double& p : row) p /= total;
}

/// The effective actions behind taking `action` in an applicable state: itself with
/// `intended`, and each other applicable action with an even share of the rest. Returns the
/// count: at most 2, since no state has more than two applicable actions; `actions` and `shares`
/// have room for every action.
inline int ExpertEffectiveActions(const BallSortingExpertState& x, SortingAction action,
                                  double intended, SortingAction* actions, double* shares) {
  actions[0] = action;
  shares[0] = 1.0;
  if (intended >= 1.0 || IsBallSortingExpertAbsorbing(x)) return 1;
  int others = 0;
  for (std::int32_t b = 0; b < kBallSortingExpertActions; ++b) {
    const auto other = static_cast<SortingAction>(b);
    if (other != action && IsBallSortingExpertActionApplicable(x, other)) actions[1 + others++] = other;
  }
  if (others == 0) return 1;
  shares[0] = intended;
  for (int k = 1; k <= others; ++k) shares[k] = (1.0 - intended) / static_cast<double>(others);
  return 1 + others;
}

}  // namespace detail

/// P(time bin | action) from the human model: each action's normal duration integrated over the
/// bins and normalised (moves to bin 1 and bin 2 share a distribution). Fails with
/// kInvalidOptions. O(actions bins 64).
[[nodiscard]] inline Status ComputeBallSortingTimeTable(const HumanTimeModel& model,
                                                        BallSortingTimeTable& table) {
  IRL_RETURN_IF_ERROR(model.Validate());
  const ActionDuration per_action[kBallSortingExpertActions] = {
      model.grab_firm,   model.grab_soft,    model.move_to_center, model.move_to_bin,
      model.move_to_bin, model.release_firm, model.release_soft};
  for (std::size_t a = 0; a < static_cast<std::size_t>(kBallSortingExpertActions); ++a) {
    detail::DiscretiseDuration(per_action[a], table.probability[a]);
  }
  return Status::kOk;
}

/// P(time bin | action) estimated from fully observed trajectories, as the dissertation builds
/// its transition function ("assuming we know the true action taken we build a distribution over
/// action times from the set of observed trajectories for each action"): the bin of the state
/// after each observed non-staying action is counted, `pseudo_count` is added to every bin, and
/// an action never seen gets the uniform distribution. Steps whose action or next state is hidden
/// are skipped. Fails with kInvalidArgument (negative pseudo_count) or kIndexOutOfRange.
/// O(steps).
[[nodiscard]] inline Status EstimateBallSortingTimeTable(const TrajectoryStorage& complete,
                                                         double pseudo_count,
                                                         BallSortingTimeTable& table) {
  if (!(pseudo_count >= 0.0) || !IsFinite(pseudo_count)) return Status::kInvalidArgument;
  for (auto& row : table.probability) {
    for (double& p : row) p = pseudo_count;
  }
  for (std::int32_t i = 0; i < complete.size(); ++i) {
    const std::span<const Step> steps = complete.Trajectory(i);
    for (std::size_t t = 0; t + 1 < steps.size(); ++t) {
      const Step& now = steps[t];
      const Step& next = steps[t + 1];
      if (!now.state_observed() || !now.action_observed() || !next.state_observed()) continue;
      if (now.state >= kBallSortingExpertStates || next.state >= kBallSortingExpertStates ||
          now.action >= kBallSortingExpertActions) {
        return Status::kIndexOutOfRange;
      }
      if (IsBallSortingExpertAbsorbing(DecodeBallSortingExpertState(now.state))) continue;
      const std::int32_t bin = DecodeBallSortingExpertState(next.state).time_bin;
      table.probability[static_cast<std::size_t>(now.action)][static_cast<std::size_t>(bin)] += 1.0;
    }
  }
  for (auto& row : table.probability) {
    double total = 0.0;
    for (const double p : row) total += p;
    for (double& p : row) p = total > 0.0 ? p / total : 1.0 / kBallSortingTimeBins;
  }
  return Status::kOk;
}

/// Fills `mdp` with the expert MDP of the file comment, with duration distributions from
/// `times`; the initial distribution is uniform over the 48 states with the hand on the table
/// and no ball held (4 types x 12 bins: the first time bin belongs to the previous ball and tells
/// nothing). Fails with kInvalidOptions, kBadProbability (a row of `times` that is not a
/// distribution), or kCapacityExceeded if the storage is smaller than options.sizes(). O(S A K).
[[nodiscard]] inline Status BuildBallSortingExpertMdp(const BallSortingExpertOptions& options,
                                                      const BallSortingTimeTable& times,
                                                      MdpStorage& mdp) {
  IRL_RETURN_IF_ERROR(options.Validate());
  for (const auto& row : times.probability) {
    double total = 0.0;
    for (const double p : row) {
      if (!(p >= 0.0 && p <= 1.0)) return Status::kBadProbability;
      total += p;
    }
    if (Abs(total - 1.0) > kRowSumTolerance) return Status::kBadProbability;
  }
  IRL_RETURN_IF_ERROR(mdp.Reset(options.sizes(), options.discount));
  for (std::int32_t s = 0; s < kBallSortingExpertStates; ++s) {
    const BallSortingExpertState x = DecodeBallSortingExpertState(s);
    for (std::int32_t a = 0; a < kBallSortingExpertActions; ++a) {
      const auto action = static_cast<SortingAction>(a);
      if (!IsBallSortingExpertActionApplicable(x, action)) continue;
      if (IsBallSortingExpertAbsorbing(x)) {
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, s, 1.0));
        continue;
      }
      SortingAction effective[kBallSortingExpertActions] = {};
      double shares[kBallSortingExpertActions] = {};
      const int count =
          detail::ExpertEffectiveActions(x, action, options.intended_probability, effective, shares);
      for (int k = 0; k < count; ++k) {
        const std::span<const double> row = times.Row(effective[k]);
        for (std::int32_t b = 0; b < kBallSortingTimeBins; ++b) {
          const double p = shares[k] * row[static_cast<std::size_t>(b)];
          if (p == 0.0) continue;
          const std::int32_t next = BallSortingExpertStateIndex(BallSortingExpertOutcome(x, effective[k], b));
          IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, next, p));
        }
      }
      // The bin feature marks the choice of bin, the move from the centre to it with the ball
      // held (see the file comment for why it is not on the hidden release).
      const bool to_bin = action == SortingAction::kMoveToBin1 || action == SortingAction::kMoveToBin2;
      if (to_bin && x.location == HandLocation::kCenter && x.holding) {
        const std::int32_t bin = action == SortingAction::kMoveToBin1 ? 1 : 2;
        IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, BallSortingBinFeature(bin, x.ball_type), 1.0));
      }
      if (action == SortingAction::kGrabSoft || action == SortingAction::kReleaseSoft) {
        IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, BallSortingGentleFeature(x.ball_type), 1.0));
      }
    }
  }
  double initial[kBallSortingExpertStates] = {};
  const double share = 1.0 / static_cast<double>(kBallTypes * kBallSortingTimeBins);
  for (std::int32_t type = 0; type < kBallTypes; ++type) {
    for (std::int32_t b = 0; b < kBallSortingTimeBins; ++b) {
      initial[BallSortingExpertStateIndex({HandLocation::kOnTable, type, false, b})] = share;
    }
  }
  return mdp.SetInitial(initial);
}

/// As above, with the duration distributions of the human model `options.time`.
[[nodiscard]] inline Status BuildBallSortingExpertMdp(const BallSortingExpertOptions& options,
                                                      MdpStorage& mdp) {
  BallSortingTimeTable times;
  IRL_RETURN_IF_ERROR(ComputeBallSortingTimeTable(options.time, times));
  return BuildBallSortingExpertMdp(options, times, mdp);
}

// ---------------------------------------------------------------------------------------------
// Human demonstrations
// ---------------------------------------------------------------------------------------------

/// How many balls the human sorts and what the observer sees of it.
struct HumanDemonstrationOptions {
  /// Bound on balls_per_type: the generator keeps the ball order in a local array.
  static constexpr std::int32_t kMaxBallsPerType = 64;

  std::int32_t balls_per_type = kBallsPerType;  ///< 6 of each type: 24 balls
  bool shuffle = true;                          ///< present the balls in a random order
  /// Hide the grab and release actions (kHidden) in the observed trajectories, as the camera
  /// cannot tell a soft grip from a firm one. False gives the occlusion-free control.
  bool hide_grab_and_release = true;

  /// kOk iff 1 <= balls_per_type <= kMaxBallsPerType.
  [[nodiscard]] Status Validate() const {
    return balls_per_type >= 1 && balls_per_type <= kMaxBallsPerType ? Status::kOk
                                                                     : Status::kInvalidOptions;
  }
};

/// Steps per demonstration: grab, move to centre, move to bin, release, and the terminal state.
inline constexpr std::int32_t kBallSortingDemonstrationSteps = 5;

/// Generates one trajectory per ball (4 * balls_per_type of them, agent 0) from the human model:
/// the hand starts on the table with no ball held and a uniformly drawn time bin; it follows
/// HumanSortingAction; the next state follows the expert MDP's dynamics (with
/// `expert.intended_probability`), its time bin drawn from the acting action's duration
/// distribution; the trajectory ends with the absorbing state reached and its staying action.
/// Every trajectory has 5 steps (kBallSortingDemonstrationSteps). In `observed` every state is
/// visible and the grab and release actions are kHidden (unless switched off); `complete`, if
/// given, receives the same trajectories with every action. Draws from `rng` in a fixed order
/// (the shuffle, then per ball the first time bin, and per step an outcome when
/// intended_probability < 1 and a time bin), so a seed fixes the result on every target. Fails
/// with kInvalidOptions, or kCapacityExceeded when a storage is full. O(balls).
[[nodiscard]] inline Status GenerateHumanDemonstrations(const BallSortingExpertOptions& expert,
                                                        const HumanDemonstrationOptions& options,
                                                        Rng& rng, TrajectoryStorage& observed,
                                                        TrajectoryStorage* complete = nullptr) {
  IRL_RETURN_IF_ERROR(expert.Validate());
  IRL_RETURN_IF_ERROR(options.Validate());
  BallSortingTimeTable times;
  IRL_RETURN_IF_ERROR(ComputeBallSortingTimeTable(expert.time, times));
  DiscreteSampler<kBallSortingTimeBins> bins[kBallSortingExpertActions];
  for (std::int32_t a = 0; a < kBallSortingExpertActions; ++a) {
    IRL_RETURN_IF_ERROR(bins[a].Set(times.Row(static_cast<SortingAction>(a))));
  }
  std::int32_t order[kBallTypes * HumanDemonstrationOptions::kMaxBallsPerType] = {};
  const std::int32_t balls = kBallTypes * options.balls_per_type;
  for (std::int32_t i = 0; i < balls; ++i) order[i] = i % kBallTypes;
  if (options.shuffle) {
    for (std::int32_t i = balls - 1; i > 0; --i) {
      const auto j = static_cast<std::int32_t>(rng.UniformBelow(static_cast<std::uint32_t>(i + 1)));
      const std::int32_t t = order[i];
      order[i] = order[j];
      order[j] = t;
    }
  }
  for (std::int32_t ball = 0; ball < balls; ++ball) {
    IRL_RETURN_IF_ERROR(observed.Begin(0));
    if (complete != nullptr) IRL_RETURN_IF_ERROR(complete->Begin(0));
    BallSortingExpertState x{HandLocation::kOnTable, order[ball], false,
                             static_cast<std::int32_t>(rng.UniformBelow(
                                 static_cast<std::uint32_t>(kBallSortingTimeBins)))};
    // Every path has 5 steps whatever intended_probability is (a slip only changes the bin the
    // ball goes to); the bound is a safeguard.
    for (int step = 0; step < 16; ++step) {
      const SortingAction action = HumanSortingAction(x);
      const std::int32_t s = BallSortingExpertStateIndex(x);
      const bool hide = options.hide_grab_and_release && IsHiddenSortingAction(action);
      IRL_RETURN_IF_ERROR(observed.Append(Step{s, hide ? kHidden : static_cast<std::int32_t>(action)}));
      if (complete != nullptr) IRL_RETURN_IF_ERROR(complete->Append(Step{s, static_cast<std::int32_t>(action)}));
      if (IsBallSortingExpertAbsorbing(x)) break;
      SortingAction effective[kBallSortingExpertActions] = {};
      double shares[kBallSortingExpertActions] = {};
      const int count =
          detail::ExpertEffectiveActions(x, action, expert.intended_probability, effective, shares);
      int pick = 0;
      if (count > 1) {
        const double u = rng.NextDouble();
        double cumulative = 0.0;
        for (int k = 0; k < count; ++k) {
          cumulative += shares[k];
          pick = k;
          if (u < cumulative) break;
        }
      }
      const int bin = bins[static_cast<std::int32_t>(effective[pick])].Sample(rng);
      x = BallSortingExpertOutcome(x, effective[pick], bin);
    }
  }
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
// Robot MDP and the task score
// ---------------------------------------------------------------------------------------------

/// Where a ball is in the robot's MDP.
enum class RobotBallPlace : std::int32_t { kSortingLocation = 0, kBin1 = 1, kBin2 = 2, kDropped = 3 };

/// The robot's actions, in MDP action order.
enum class RobotSortingAction : std::int32_t {
  kBin1Firm = 0,
  kBin1Soft = 1,
  kBin2Firm = 2,
  kBin2Soft = 3,
};

/// Robot states: each ball type at the sorting location, at bin 1, at bin 2, dropped.
inline constexpr std::int32_t kBallSortingRobotStates = 4 * kBallTypes;
/// Robot actions: sort to bin 1 or 2, firmly or softly.
inline constexpr std::int32_t kBallSortingRobotActions = 4;
/// Successor slots: the bin and the dropped state.
inline constexpr std::int32_t kBallSortingRobotSuccessors = 2;

/// FixedMdp that holds the robot MDP.
using BallSortingRobotMdp = FixedMdp<kBallSortingRobotStates, kBallSortingRobotActions,
                                     kBallSortingRobotSuccessors, kBallSortingRobotFeatures>;

/// State index place * 4 + type. O(1).
[[nodiscard]] constexpr std::int32_t BallSortingRobotState(RobotBallPlace place, std::int32_t type) {
  return static_cast<std::int32_t>(place) * kBallTypes + type;
}
/// The bin (1 or 2) a robot action sorts to.
[[nodiscard]] constexpr std::int32_t RobotActionBin(RobotSortingAction action) {
  return action == RobotSortingAction::kBin1Firm || action == RobotSortingAction::kBin1Soft ? 1 : 2;
}
/// True for the soft grip.
[[nodiscard]] constexpr bool IsSoftRobotAction(RobotSortingAction action) {
  return action == RobotSortingAction::kBin1Soft || action == RobotSortingAction::kBin2Soft;
}

/// The robot arm's grip success rates.
struct BallSortingRobotOptions {
  double soft_success = 0.83;  ///< a soft sort reaches its bin (appendix A.1.1)
  double firm_success = 0.89;  ///< a firm sort reaches its bin
  double discount = 0.9;

  /// kOk iff both rates are in [0, 1] and discount in [0, 1); else kInvalidOptions.
  [[nodiscard]] Status Validate() const {
    const bool ok = soft_success >= 0.0 && soft_success <= 1.0 && firm_success >= 0.0 &&
                    firm_success <= 1.0 && discount >= 0.0 && discount < 1.0;
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
  /// Run-time sizes of the robot MDP (fixed).
  [[nodiscard]] static constexpr MdpSizes sizes() {
    return MdpSizes{kBallSortingRobotStates, kBallSortingRobotActions, kBallSortingRobotSuccessors,
                    kBallSortingRobotFeatures};
  }
};

/// Fills `mdp` with the robot MDP of the file comment: from the sorting location every action
/// reaches its bin with the grip's success probability and the dropped state otherwise; the bins
/// and the dropped state are absorbing under every action, with zero features; the initial
/// distribution is uniform over the four sorting states. Fails with kInvalidOptions or
/// kCapacityExceeded. O(S A).
[[nodiscard]] inline Status BuildBallSortingRobotMdp(const BallSortingRobotOptions& options,
                                                     MdpStorage& mdp) {
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(mdp.Reset(BallSortingRobotOptions::sizes(), options.discount));
  for (std::int32_t s = 0; s < kBallSortingRobotStates; ++s) {
    for (std::int32_t a = 0; a < kBallSortingRobotActions; ++a) {
      if (s >= kBallTypes) {
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, s, 1.0));
        continue;
      }
      const std::int32_t type = s;
      const auto action = static_cast<RobotSortingAction>(a);
      const std::int32_t bin = RobotActionBin(action);
      const double success = IsSoftRobotAction(action) ? options.soft_success : options.firm_success;
      const RobotBallPlace place = bin == 1 ? RobotBallPlace::kBin1 : RobotBallPlace::kBin2;
      if (success > 0.0) {
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, BallSortingRobotState(place, type), success));
      }
      if (success < 1.0) {
        IRL_RETURN_IF_ERROR(
            mdp.AddTransition(s, a, BallSortingRobotState(RobotBallPlace::kDropped, type), 1.0 - success));
      }
      IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, BallSortingBinFeature(bin, type), success));
      IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, kBallSortingDroppedFeature, 1.0 - success));
      if (IsSoftRobotAction(action)) {
        IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, BallSortingGentleFeature(type), 1.0));
      }
    }
  }
  double initial[kBallSortingRobotStates] = {};
  for (std::int32_t type = 0; type < kBallTypes; ++type) initial[type] = 1.0 / kBallTypes;
  return mdp.SetInitial(initial);
}

/// The columns of Table 4.1, plus balls that reached the wrong bin. Counts are expectations
/// (ScoreRobotSortingPolicy) or one run's outcome (SimulateRobotSorting).
struct BallSortingScore {
  double sorted = 0.0;     ///< balls that reached their own bin
  double wrong_bin = 0.0;  ///< balls that reached the other bin
  double dropped = 0.0;    ///< balls dropped on the way
  double damaged = 0.0;    ///< soft balls handled with the firm grip
};

namespace detail {

inline Status CheckRobotPolicy(const MdpView& robot, std::span<const std::int32_t> policy,
                               std::int32_t balls_per_type) {
  if (robot.num_states() != kBallSortingRobotStates || robot.num_actions() != kBallSortingRobotActions ||
      policy.size() != static_cast<std::size_t>(kBallSortingRobotStates) || balls_per_type < 0) {
    return Status::kInvalidArgument;
  }
  for (std::int32_t type = 0; type < kBallTypes; ++type) {
    const std::int32_t a = policy[static_cast<std::size_t>(type)];
    if (a < 0 || a >= kBallSortingRobotActions) return Status::kIndexOutOfRange;
    if (!robot.IsApplicable(type, a)) return Status::kNotApplicable;
  }
  return Status::kOk;
}

}  // namespace detail

/// Scores a deterministic robot policy (one action per robot state; only the four sorting
/// states matter) on `balls_per_type` balls of each type, by exact expectation under the robot
/// MDP's own transition probabilities: a ball of type x sorted with action a reaches a's bin with
/// T(x, a, bin) and is dropped with T(x, a, dropped); it counts as sorted if that bin is its own
/// and as wrong_bin otherwise. Every soft ball handled with the firm grip counts as damaged,
/// whether or not it is then dropped: the grip deforms it when it closes. Fails with
/// kInvalidArgument (sizes, or a model that is not the robot MDP), kIndexOutOfRange or
/// kNotApplicable (policy). O(types).
[[nodiscard]] inline Status ScoreRobotSortingPolicy(const MdpView& robot,
                                                    std::span<const std::int32_t> policy,
                                                    std::int32_t balls_per_type,
                                                    BallSortingScore* score) {
  IRL_RETURN_IF_ERROR(detail::CheckRobotPolicy(robot, policy, balls_per_type));
  if (score == nullptr) return Status::kInvalidArgument;
  *score = BallSortingScore{};
  const auto n = static_cast<double>(balls_per_type);
  for (std::int32_t type = 0; type < kBallTypes; ++type) {
    const std::int32_t a = policy[static_cast<std::size_t>(type)];
    const auto action = static_cast<RobotSortingAction>(a);
    const std::int32_t bin = RobotActionBin(action);
    const RobotBallPlace place = bin == 1 ? RobotBallPlace::kBin1 : RobotBallPlace::kBin2;
    const double arrive = robot.Transition(type, a, BallSortingRobotState(place, type));
    const double drop = robot.Transition(type, a, BallSortingRobotState(RobotBallPlace::kDropped, type));
    (bin == CorrectBin(type) ? score->sorted : score->wrong_bin) += n * arrive;
    score->dropped += n * drop;
    if (IsSoftBall(type) && !IsSoftRobotAction(action)) score->damaged += n;
  }
  return Status::kOk;
}

/// One run of the robot on `balls_per_type` balls of each type, outcomes drawn from the robot
/// MDP's transitions with the integer sampler (one draw per ball, type by type): integer counts
/// like those of Table 4.1, counted as in ScoreRobotSortingPolicy. Fails as
/// ScoreRobotSortingPolicy, or as QuantiseWeights on a broken row. O(balls).
[[nodiscard]] inline Status SimulateRobotSorting(const MdpView& robot,
                                                 std::span<const std::int32_t> policy,
                                                 std::int32_t balls_per_type, Rng& rng,
                                                 BallSortingScore* score) {
  IRL_RETURN_IF_ERROR(detail::CheckRobotPolicy(robot, policy, balls_per_type));
  if (score == nullptr) return Status::kInvalidArgument;
  *score = BallSortingScore{};
  for (std::int32_t type = 0; type < kBallTypes; ++type) {
    const std::int32_t a = policy[static_cast<std::size_t>(type)];
    const auto action = static_cast<RobotSortingAction>(a);
    const int count = robot.SuccessorCount(type, a);
    double weights[kBallSortingRobotSuccessors] = {};
    std::int32_t next[kBallSortingRobotSuccessors] = {};
    if (count > kBallSortingRobotSuccessors) return Status::kTooManySuccessors;
    for (int k = 0; k < count; ++k) {
      weights[k] = robot.Probability(type, a, k);
      next[k] = robot.Next(type, a, k);
    }
    std::uint32_t thresholds[kBallSortingRobotSuccessors] = {};
    const auto used = static_cast<std::size_t>(count);
    IRL_RETURN_IF_ERROR(QuantiseWeights(std::span<const double>(weights, used),
                                        std::span<std::uint32_t>(thresholds, used)));
    for (std::int32_t ball = 0; ball < balls_per_type; ++ball) {
      const std::int32_t s = next[SampleQuantised(std::span<const std::uint32_t>(thresholds, used), rng)];
      const auto place = static_cast<RobotBallPlace>(s / kBallTypes);
      if (place == RobotBallPlace::kDropped) {
        score->dropped += 1.0;
      } else {
        const std::int32_t bin = place == RobotBallPlace::kBin1 ? 1 : 2;
        (bin == CorrectBin(type) ? score->sorted : score->wrong_bin) += 1.0;
      }
      if (IsSoftBall(type) && !IsSoftRobotAction(action)) score->damaged += 1.0;
    }
  }
  return Status::kOk;
}

}  // namespace irl
