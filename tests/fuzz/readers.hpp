#pragma once
// The fuzz targets of the host file readers, shared by the libFuzzer binaries (irl_fuzz_<name>)
// and by fuzz_replay_test, which feeds them the seed corpus and every saved regression input.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace irl::host::fuzz {

/// What one input did to a target.
struct Outcome {
  /// True when the reader returned a value; false when it returned an Error.
  bool loaded = false;
  /// The reader's one-line message when it returned an Error; empty when it loaded.
  std::string message;
  /// Empty when every property held; otherwise what went wrong, e.g. "the round trip failed:
  /// ...". The fuzzers stop (__builtin_trap) on a non-empty violation; the replay test fails.
  std::string violation;
};

/// One reader under test. `run` feeds it `size` bytes as the contents of the file `file_name`
/// and checks the properties every reader must have: an Error names `file_name`, has a
/// non-empty problem and a one-line Message() without control characters; a value passes the reader's Check... against the
/// fixed MDP of readers.cpp (or is rejected with such an Error) and, where a Format... writer
/// exists, formats to text that reads back to the same value.
struct Target {
  std::string_view name;       ///< "mdp": the binary is irl_fuzz_mdp, the corpus tests/fuzz/corpus/mdp
  std::string_view file_name;  ///< the name the reader is given, e.g. "fuzz.json"
  Outcome (*run)(const std::uint8_t* data, std::size_t size);
};

/// Every target, in the order of the table in readers.cpp.
[[nodiscard]] std::span<const Target> Targets();

/// The target called `name`, or nullptr.
[[nodiscard]] const Target* FindTarget(std::string_view name);

}  // namespace irl::host::fuzz
