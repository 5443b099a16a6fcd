#pragma once
/// \file
/// Vector-backed containers for the core's MDP and trajectory storage, sized at run time for
/// models read from files, and a heap-backed arena for workspaces.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "irl/core/arena.hpp"
#include "irl/core/status.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl::host {

/// An MDP whose arrays live on the heap, allocated once for a capacity given at construction.
/// After construction it is Reset to that capacity (no action applicable, zero features, uniform
/// initial distribution); Reset may later shrink it to any sizes within the capacity. Not
/// copyable or movable (the base refers to the arrays); hold it in a std::unique_ptr to pass it on.
class HostMdp final : public MdpStorage {
 public:
  /// Allocates S A K slots, S A counts, S A F features and S initial probabilities for
  /// `capacity` (negative sizes count as zero) and calls Reset(capacity, discount); see
  /// `reset_status()`. Memory: about (12 K + 8 F + 1) S A + 8 S bytes.
  explicit HostMdp(const MdpSizes& capacity, double discount = 0.0);

  /// What the Reset in the constructor returned: kOk, or kInvalidArgument when the capacity or
  /// the discount is one that MdpStorage::Reset refuses (then the sizes are all zero).
  [[nodiscard]] Status reset_status() const { return reset_status_; }
  /// The sizes the arrays were allocated for.
  [[nodiscard]] const MdpSizes& capacity() const { return capacity_; }

  /// Where each state is drawn (x, y per state: 2 S numbers), or empty: the optional
  /// `positions` of an irl-mdp/1 file, for pictures (tools/plot_mdp.py). No algorithm reads it.
  std::vector<double> positions;

 private:
  MdpSizes capacity_{};
  std::vector<std::int32_t> next_;
  std::vector<double> probability_;
  std::vector<std::uint8_t> count_;
  std::vector<double> features_;
  std::vector<double> initial_;
  Status reset_status_ = Status::kOk;
};

/// A set of trajectories with heap-allocated capacity: at most `max_trajectories` trajectories
/// and `max_steps` steps in all (each clamped to what the core's 32-bit offsets can index).
/// Not copyable or movable.
class HostTrajectories final : public TrajectoryStorage {
 public:
  /// Allocates the arrays and leaves the set empty. Memory: 8 max_steps + 8 max_trajectories bytes.
  HostTrajectories(std::size_t max_trajectories, std::size_t max_steps);

 private:
  std::vector<Step> steps_;
  std::vector<std::int32_t> offsets_;
  std::vector<std::int32_t> agents_;
};

/// A transition-feature model (chapter 5) whose arrays live on the heap, for `states` x `actions`
/// state-actions (negative counts as zero). Starts with no size set: call Reset. Not copyable
/// or movable. Memory: 12 S A bytes.
class HostTransitionFeatures final : public TransitionFeatureStorage {
 public:
  HostTransitionFeatures(std::int32_t states, std::int32_t actions);

 private:
  std::vector<std::int32_t> intended_;
  std::vector<TransitionFeatureMask> uses_;
};

/// A heap buffer with an Arena over it, for workspaces sized at run time: allocate once with
/// the sum of the workspaces' Bytes(...), then Create each workspace from `arena()`.
class HostArena {
 public:
  /// Allocates `bytes` plus the slack one alignment step may cost.
  explicit HostArena(std::size_t bytes);
  HostArena(const HostArena&) = delete;
  HostArena& operator=(const HostArena&) = delete;

  /// The arena over the buffer; workspaces are carved from it.
  [[nodiscard]] Arena& arena() { return arena_; }

 private:
  std::vector<std::byte> buffer_;
  Arena arena_;
};

}  // namespace irl::host
