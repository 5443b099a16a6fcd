#pragma once
/// \file
/// The library's version: the one place it is written. CMake reads it from this file for
/// project(), the package files and the programs' --version and result JSON.

namespace irl {

/// major.minor.patch; a change of minor may change the API (0.x) or the numbers a learner gives.
inline constexpr const char kVersion[] = "0.1.0";

}  // namespace irl
