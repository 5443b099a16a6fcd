#pragma once
/// \file
/// Outcome codes shared by every algorithm in the core.
///
/// Two separate enums, after OSQP: `Status` says whether a call could be carried out at all (bad
/// input, capacity, numerical breakdown); `Termination` says how a solve that did run came to an
/// end. A solve that stops at its deadline returns `Status::kOk` and `Termination::kDeadline`, with
/// its best answer so far in the outputs.

#include <cstdint>

namespace irl {

/// What went wrong, if anything. `kOk` is the only success value.
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidOptions,       ///< an Options struct failed its Validate()
  kInvalidArgument,      ///< a size, index or span given to a function is out of range
  kCapacityExceeded,     ///< run-time sizes exceed the compile-time capacity or a workspace
  kIndexOutOfRange,      ///< a state, action or feature index in model data is out of range
  kBadProbability,       ///< a probability is negative, above 1, or not finite
  kRowNotNormalised,     ///< a (state, action) row's probabilities do not sum to 1 within 1e-6
  kNoApplicableAction,   ///< some state has no applicable action
  kTooManySuccessors,    ///< a (state, action) has more successors than kMaxSuccessors
  kNotApplicable,        ///< an action was used where it is not applicable
  kZeroWeights,          ///< a discrete distribution has no positive weight
  kNumericalFailure,     ///< a NaN or infinity appeared, or a linear system was singular
  kHiddenData,           ///< a hidden step was found where the algorithm needs complete data
  kAfterTerminal,        ///< a trajectory goes on after a step in a terminal state
};

/// How a solve ended.
enum class Termination : std::uint8_t {
  kConverged = 0,    ///< the stopping tolerance was met
  kIterationLimit,   ///< max_iterations was reached first
  kDeadline,         ///< the deadline passed first; outputs hold the last complete iterate
};

/// A short English sentence for a Status; never null.
[[nodiscard]] constexpr const char* StatusMessage(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidOptions: return "invalid options";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kIndexOutOfRange: return "index out of range";
    case Status::kBadProbability: return "probability not in [0, 1]";
    case Status::kRowNotNormalised: return "transition probabilities do not sum to 1";
    case Status::kNoApplicableAction: return "state has no applicable action";
    case Status::kTooManySuccessors: return "too many successors for one state-action";
    case Status::kNotApplicable: return "action not applicable in state";
    case Status::kZeroWeights: return "distribution has no positive weight";
    case Status::kNumericalFailure: return "numerical failure";
    case Status::kHiddenData: return "hidden step where complete data is required";
    case Status::kAfterTerminal: return "trajectory goes on after a terminal state";
  }
  return "unknown status";
}

/// The name of a Termination as used in JSON output ("converged", "iteration_limit", "deadline").
[[nodiscard]] constexpr const char* TerminationName(Termination termination) {
  switch (termination) {
    case Termination::kConverged: return "converged";
    case Termination::kIterationLimit: return "iteration_limit";
    case Termination::kDeadline: return "deadline";
  }
  return "unknown";
}

/// Returns from the enclosing function when `expr` is not `Status::kOk`.
#define IRL_RETURN_IF_ERROR(expr)              \
  do {                                         \
    const ::irl::Status irl_status_ = (expr);  \
    if (irl_status_ != ::irl::Status::kOk) {   \
      return irl_status_;                      \
    }                                          \
  } while (false)

}  // namespace irl
