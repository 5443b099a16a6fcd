#pragma once
/// \file
/// The sweeps R1-R9, R16 and R18, and l2 (the L2 weight and restarts that the learners' defaults are
/// chosen from): for each experiment its points, trial counts, columns and trial function, built from
/// the command-line flags.

#include <string>
#include <vector>

#include "experiment.hpp"

namespace irl::experiments {

/// One experiment the program can run.
struct ExperimentInfo {
  const char* name;          ///< "r1" .. "r9", "r16", "r18", "l2"
  const char* figure;        ///< where in the dissertation ("defaults" for l2, which is not a figure)
  int default_trials;        ///< per point, chosen so that the sweep takes minutes on two cores
  int full_trials;           ///< per point with --full (the dissertation's count where it gives one)
  const char* extra_flags;   ///< help text for the flags only this sweep takes
};

/// Every experiment, in order.
[[nodiscard]] const std::vector<ExperimentInfo>& Experiments();

/// Flags that only some sweeps take; each takes those its help line (`extra_flags`) lists.
[[nodiscard]] const std::vector<std::string>& ExtraValueFlags();
/// Whether `experiment`'s help line lists --`flag`.
[[nodiscard]] bool TakesFlag(const std::string& experiment, const std::string& flag);

/// Builds the sweep `name` from `flags`. Returns false and sets `error` on an unknown name or a
/// bad flag value.
[[nodiscard]] bool MakeSweep(const std::string& name, const Flags& flags, Sweep* sweep, std::string* error);

}  // namespace irl::experiments
