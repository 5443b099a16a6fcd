#pragma once
/// \file
/// The fugitive reconnaissance domain of section 4.4.1 (Fig. 4.2): a UAV watches a fugitive move
/// over a grid of sectors towards a safe sector; foliage, and the UAV's own position, hide some
/// sectors from view. The experiments R3-R5 (Fig. 4.4) learn the fugitive's reward from short
/// trajectories with no occlusion, with the last column occluded, and with an occlusion that
/// changes at random between trajectories.
///
/// Grid size. Sectors are named by 1-based coordinates (x, y), x the column counted from the west
/// and y the row counted from the south, and the default grid is 4 columns by 3 rows (12 states).
/// The text names the goal (4, 3) and the penalty (4, 2) and says both lie in the last column and
/// are terminal: that is exactly the 4 x 3 grid world of Russell and Norvig, whose terminal +1 and
/// -1 cells are (4, 3) and (4, 2) in 1-based coordinates. A 0-based reading would need 5 columns
/// and would leave the height open; the 1-based reading fixes both. Unlike that textbook grid there
/// is no blocked cell: the dissertation says the states are "simply the coordinates of each
/// sector", and its foliage hides sectors from the UAV without stopping the fugitive.
///
/// Dynamics. Four actions move north, east, south and west. The intended move succeeds with
/// probability `success_probability` (0.9) and the remaining mass is spread evenly over the
/// outcomes of the three other actions; a move into the edge of the grid leaves the fugitive where
/// it is, so outcomes that coincide add up.
///
/// Terminal sectors. The goal and the penalty sector are absorbing: every action there leads back
/// to the same sector with probability 1 (the MDP file format's convention for terminal states),
/// so a trajectory that reaches one stays in it for its remaining steps.
///
/// Features, phi(s, a) for every applicable state-action:
///  - 0, cost of movement: 1 everywhere (the true weight is negative);
///  - 1, goal reached: 1 for every action taken in the goal sector;
///  - 2, penalty reached: 1 for every action taken in the penalty sector.
/// "Reached" is a feature of the state-actions taken in the terminal sector rather than of the
/// move that enters it, for two reasons. The features are then visible exactly when the sector is:
/// occluding the last column hides every goal and penalty feature from a learner that drops
/// hidden steps, which is the failure of MaxEnt IRL that Fig. 4.4b shows; a feature on the
/// entering move would be seen from the visible column next to it. And with an absorbing sector a
/// per-step feature is equivalent to a one-off reward on arrival scaled by 1 / (1 - discount), so
/// nothing is lost by it.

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

/// The fugitive's actions, in MDP action order.
enum class FugitiveAction : std::int32_t { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };

/// Actions: the four cardinal moves.
inline constexpr std::int32_t kFugitiveActions = 4;
/// Successor slots per state-action: four actions have at most four distinct outcomes.
inline constexpr std::int32_t kFugitiveSuccessors = 4;
/// Features: cost of movement, goal reached, penalty reached.
inline constexpr std::int32_t kFugitiveFeatures = 3;
/// Feature index of the cost of movement (1 for every state-action).
inline constexpr std::int32_t kFugitiveMoveCostFeature = 0;
/// Feature index of "goal state reached" (1 for every action taken in the goal sector).
inline constexpr std::int32_t kFugitiveGoalFeature = 1;
/// Feature index of "penalty state reached" (1 for every action taken in the penalty sector).
inline constexpr std::int32_t kFugitivePenaltyFeature = 2;

/// Width, height and state count of the default grid.
inline constexpr std::int32_t kFugitiveDefaultWidth = 4;
inline constexpr std::int32_t kFugitiveDefaultHeight = 3;
inline constexpr std::int32_t kFugitiveDefaultStates = kFugitiveDefaultWidth * kFugitiveDefaultHeight;

/// True weights (move cost, goal, penalty): a small cost per step against a reward of 1 in the
/// goal and -1 in the penalty sector, the proportions of the textbook grid world. With discount
/// 0.9 the goal's absorbing value is (1 - 0.1) / (1 - 0.9) = 9 and the penalty's is -11, so the
/// optimal policy heads for the goal from every sector and steers round the penalty.
inline constexpr std::array<double, kFugitiveFeatures> kFugitiveTrueWeights = {-0.1, 1.0, -1.0};

/// A sector by its 1-based coordinates: x the column from the west, y the row from the south.
struct FugitiveSector {
  std::int32_t x = 0;
  std::int32_t y = 0;
  friend constexpr bool operator==(const FugitiveSector&, const FugitiveSector&) = default;
};

/// The grid, its dynamics and the true reward.
struct FugitiveOptions {
  std::int32_t width = kFugitiveDefaultWidth;    ///< columns, x = 1 .. width
  std::int32_t height = kFugitiveDefaultHeight;  ///< rows, y = 1 .. height
  FugitiveSector goal{4, 3};                     ///< the true safe sector
  FugitiveSector penalty{4, 2};                  ///< the other candidate sector
  double success_probability = 0.9;              ///< chance that the intended move happens
  double discount = 0.9;
  std::array<double, kFugitiveFeatures> true_weights = kFugitiveTrueWeights;

  /// Number of states, one per sector.
  [[nodiscard]] constexpr std::int32_t states() const { return width * height; }
  /// Run-time sizes of the MDP that BuildFugitiveMdp writes.
  [[nodiscard]] constexpr MdpSizes sizes() const {
    return MdpSizes{states(), kFugitiveActions, kFugitiveSuccessors, kFugitiveFeatures};
  }
  /// True iff the sector lies on the grid.
  [[nodiscard]] constexpr bool Contains(FugitiveSector sector) const {
    return sector.x >= 1 && sector.x <= width && sector.y >= 1 && sector.y <= height;
  }
  /// kOk iff the grid is at most 1024 x 1024, goal and penalty are distinct sectors of the grid, success_probability lies in [0, 1], discount in [0, 1) and the weights
  /// are finite; else kInvalidOptions.
  [[nodiscard]] Status Validate() const {
    bool ok = width >= 1 && height >= 1 && width <= 1024 && height <= 1024 && width * height >= 2 &&
              Contains(goal) && Contains(penalty) && !(goal == penalty) &&
              success_probability >= 0.0 && success_probability <= 1.0 && discount >= 0.0 &&
              discount < 1.0;
    for (const double w : true_weights) ok = ok && IsFinite(w);
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
};

/// FixedMdp sized for the default 4 x 3 grid; larger grids use FixedMdp<W * H, 4, 4, 3>.
using FugitiveMdp = FixedMdp<kFugitiveDefaultStates, kFugitiveActions, kFugitiveSuccessors,
                             kFugitiveFeatures>;

/// The state index of a sector, (y - 1) * width + (x - 1), or kHidden if it lies off the grid. O(1).
[[nodiscard]] constexpr std::int32_t FugitiveState(const FugitiveOptions& options,
                                                   FugitiveSector sector) {
  return options.Contains(sector) ? (sector.y - 1) * options.width + (sector.x - 1) : kHidden;
}

/// The sector of a state index, or {0, 0} if the index is not a state of the grid. O(1).
[[nodiscard]] constexpr FugitiveSector FugitiveSectorOf(const FugitiveOptions& options,
                                                        std::int32_t state) {
  if (state < 0 || state >= options.states() || options.width < 1) return FugitiveSector{};
  return FugitiveSector{state % options.width + 1, state / options.width + 1};
}

/// True iff the state is the goal or the penalty sector (absorbing). O(1).
[[nodiscard]] constexpr bool IsFugitiveTerminal(const FugitiveOptions& options, std::int32_t state) {
  return state == FugitiveState(options, options.goal) ||
         state == FugitiveState(options, options.penalty);
}

/// Where `action` would take the fugitive from `state` if it succeeded: the neighbouring sector,
/// or `state` itself at the edge of the grid. Does not look at terminal sectors. O(1).
[[nodiscard]] constexpr std::int32_t FugitiveIntendedNext(const FugitiveOptions& options,
                                                          std::int32_t state,
                                                          FugitiveAction action) {
  FugitiveSector sector = FugitiveSectorOf(options, state);
  switch (action) {
    case FugitiveAction::kNorth: ++sector.y; break;
    case FugitiveAction::kEast: ++sector.x; break;
    case FugitiveAction::kSouth: --sector.y; break;
    case FugitiveAction::kWest: --sector.x; break;
  }
  return options.Contains(sector) ? FugitiveState(options, sector) : state;
}

/// Fills `mdp` with the fugitive MDP described in the file comment: T with the intended move at
/// success_probability and the rest spread evenly over the other three actions' outcomes, goal
/// and penalty absorbing, the three features, and a uniform initial distribution over every
/// sector ("the fugitive is started in a random state"). Fails with kInvalidOptions, or
/// kCapacityExceeded if the storage is smaller than options.sizes(). O(S A).
[[nodiscard]] inline Status BuildFugitiveMdp(const FugitiveOptions& options, MdpStorage& mdp) {
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(mdp.Reset(options.sizes(), options.discount));
  const std::int32_t goal = FugitiveState(options, options.goal);
  const std::int32_t penalty = FugitiveState(options, options.penalty);
  const double slip = (1.0 - options.success_probability) / static_cast<double>(kFugitiveActions - 1);
  for (std::int32_t s = 0; s < options.states(); ++s) {
    const bool terminal = s == goal || s == penalty;
    for (std::int32_t a = 0; a < kFugitiveActions; ++a) {
      if (terminal) {
        IRL_RETURN_IF_ERROR(mdp.AddTransition(s, a, s, 1.0));
      } else {
        for (std::int32_t b = 0; b < kFugitiveActions; ++b) {
          const double p = b == a ? options.success_probability : slip;
          if (p == 0.0) continue;
          IRL_RETURN_IF_ERROR(
              mdp.AddTransition(s, a, FugitiveIntendedNext(options, s, static_cast<FugitiveAction>(b)), p));
        }
      }
      IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, kFugitiveMoveCostFeature, 1.0));
      if (s == goal) IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, kFugitiveGoalFeature, 1.0));
      if (s == penalty) IRL_RETURN_IF_ERROR(mdp.SetFeature(s, a, kFugitivePenaltyFeature, 1.0));
    }
  }
  return Status::kOk;
}

/// Writes the true weights (move cost, goal, penalty) into `weights` (3 entries). Fails with
/// kInvalidArgument on another size.
[[nodiscard]] inline Status FugitiveTrueWeights(const FugitiveOptions& options, std::span<double> weights) {
  if (weights.size() != static_cast<std::size_t>(kFugitiveFeatures)) return Status::kInvalidArgument;
  for (std::size_t f = 0; f < weights.size(); ++f) weights[f] = options.true_weights[f];
  return Status::kOk;
}

/// The occlusion of Fig. 4.4b: hidden[s] = 1 for every sector in the last column (x = width,
/// which holds both terminal sectors by default), 0 elsewhere. `hidden` has one entry per state.
/// Returns the number of hidden sectors in `hidden_count` if given. Fails with kInvalidOptions or
/// kInvalidArgument (size). O(S).
[[nodiscard]] inline Status FugitiveLastColumnOcclusion(const FugitiveOptions& options,
                                                        std::span<std::uint8_t> hidden,
                                                        std::int32_t* hidden_count = nullptr) {
  IRL_RETURN_IF_ERROR(options.Validate());
  if (hidden.size() != static_cast<std::size_t>(options.states())) return Status::kInvalidArgument;
  std::int32_t count = 0;
  for (std::int32_t s = 0; s < options.states(); ++s) {
    const bool last = FugitiveSectorOf(options, s).x == options.width;
    hidden[static_cast<std::size_t>(s)] = last ? 1 : 0;
    count += last ? 1 : 0;
  }
  if (hidden_count != nullptr) *hidden_count = count;
  return Status::kOk;
}

/// How the moving UAV sees the grid (Fig. 4.4c): before each trajectory it hovers over a sector
/// drawn uniformly at random and sees the sectors within `view_radius` of it in both x and y (a
/// square window: its camera's footprint); foliage hides the rest. On the default 4 x 3 grid a
/// radius of 1 hides between 3 and 8 of the 12 sectors, 6.17 on average ("high levels of
/// occlusion which changes randomly between trajectories").
struct FugitiveUavOptions {
  std::int32_t view_radius = 1;  ///< half-width of the square window, in sectors

  /// kOk iff view_radius >= 0.
  [[nodiscard]] Status Validate() const { return view_radius >= 0 ? Status::kOk : Status::kInvalidOptions; }
};

/// Draws one UAV position from `rng` (one UniformBelow(S) call) and writes its occlusion mask:
/// hidden[s] = 1 outside the view window, 0 inside. `hidden` has one entry per state. Returns the
/// UAV's sector in `uav` and the number of hidden sectors in `hidden_count` if given. Fails with
/// kInvalidOptions or kInvalidArgument (size). O(S).
[[nodiscard]] inline Status SampleFugitiveUavOcclusion(const FugitiveOptions& options,
                                                       const FugitiveUavOptions& uav_options,
                                                       Rng& rng, std::span<std::uint8_t> hidden,
                                                       FugitiveSector* uav = nullptr,
                                                       std::int32_t* hidden_count = nullptr) {
  IRL_RETURN_IF_ERROR(options.Validate());
  IRL_RETURN_IF_ERROR(uav_options.Validate());
  if (hidden.size() != static_cast<std::size_t>(options.states())) return Status::kInvalidArgument;
  const auto centre_state =
      static_cast<std::int32_t>(rng.UniformBelow(static_cast<std::uint32_t>(options.states())));
  const FugitiveSector centre = FugitiveSectorOf(options, centre_state);
  std::int32_t count = 0;
  for (std::int32_t s = 0; s < options.states(); ++s) {
    const FugitiveSector sector = FugitiveSectorOf(options, s);
    const std::int32_t dx = sector.x > centre.x ? sector.x - centre.x : centre.x - sector.x;
    const std::int32_t dy = sector.y > centre.y ? sector.y - centre.y : centre.y - sector.y;
    const bool seen = dx <= uav_options.view_radius && dy <= uav_options.view_radius;
    hidden[static_cast<std::size_t>(s)] = seen ? 0 : 1;
    count += seen ? 0 : 1;
  }
  if (uav != nullptr) *uav = centre;
  if (hidden_count != nullptr) *hidden_count = count;
  return Status::kOk;
}

/// Occludes each trajectory i >= `first` of `set` with its own UAV mask: draws a mask with
/// SampleFugitiveUavOcclusion (trajectory by trajectory, in order) into `scratch` (one entry per
/// state) and hides the state and action of every step whose state it marks. The draws depend
/// only on the seed and the number of trajectories. Fails as SampleFugitiveUavOcclusion, or with
/// kIndexOutOfRange on a state outside the grid. O(trajectories S + steps).
[[nodiscard]] inline Status OccludeFugitiveByUav(const FugitiveOptions& options,
                                                 const FugitiveUavOptions& uav_options, Rng& rng,
                                                 std::span<std::uint8_t> scratch,
                                                 TrajectoryStorage& set, std::int32_t first = 0) {
  for (std::int32_t i = first < 0 ? 0 : first; i < set.size(); ++i) {
    IRL_RETURN_IF_ERROR(SampleFugitiveUavOcclusion(options, uav_options, rng, scratch));
    for (Step& step : set.MutableTrajectory(i)) {
      if (step.state == kHidden) continue;
      if (step.state < 0 || step.state >= options.states()) return Status::kIndexOutOfRange;
      if (scratch[static_cast<std::size_t>(step.state)] != 0) step = Step{};
    }
  }
  return Status::kOk;
}

}  // namespace irl
