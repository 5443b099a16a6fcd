// Replays the fuzzers' inputs without libFuzzer: every file of tests/fuzz/corpus/<name>/ and
// tests/fuzz/regressions/<name>/ goes through the target of readers.cpp, which must report no
// violation; a rejected file must give a one-line message naming the file; valid_* seeds must
// load and invalid_* seeds must be rejected.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "readers.hpp"

namespace irl::host::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = IRL_FUZZ_DIR;

std::vector<std::string> Split(std::string_view list) {
  std::vector<std::string> names;
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    names.emplace_back(list.substr(0, comma));
    list.remove_prefix(comma == std::string_view::npos ? list.size() : comma + 1);
  }
  return names;
}

/// The regular files of `dir`, sorted; none if it does not exist.
std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool StartsWith(std::string_view text, std::string_view prefix) { return text.substr(0, prefix.size()) == prefix; }

/// Runs `file` through `target` and checks the outcome; returns whether it loaded.
bool Replay(const Target& target, const fs::path& file) {
  SCOPED_TRACE(file.string());
  const std::vector<std::uint8_t> bytes = Bytes(file);
  const Outcome outcome = target.run(bytes.data(), bytes.size());
  EXPECT_EQ(outcome.violation, "");
  if (!outcome.loaded) {
    EXPECT_TRUE(StartsWith(outcome.message, std::string(target.file_name) + ": ")) << outcome.message;
    EXPECT_EQ(outcome.message.find_first_of("\r\n"), std::string::npos) << outcome.message;
  }
  const std::string stem = file.filename().string();
  if (StartsWith(stem, "valid_")) {
    EXPECT_TRUE(outcome.loaded) << "a valid seed is rejected: " << outcome.message;
  }
  if (StartsWith(stem, "invalid_")) {
    EXPECT_FALSE(outcome.loaded) << "an invalid seed loads";
  }
  return outcome.loaded;
}

TEST(FuzzTargets, MatchTheListThatCMakeBuilds) {
  std::vector<std::string> table;
  for (const Target& target : Targets()) table.emplace_back(target.name);
  EXPECT_EQ(table, Split(IRL_FUZZ_TARGET_LIST));
}

TEST(FuzzTargets, EveryCorpusAndRegressionDirectoryBelongsToATarget) {
  for (const char* kind : {"corpus", "regressions"}) {
    if (!fs::is_directory(kFuzzDir / kind)) continue;
    for (const fs::directory_entry& entry : fs::directory_iterator(kFuzzDir / kind)) {
      EXPECT_NE(FindTarget(entry.path().filename().string()), nullptr) << entry.path();
    }
  }
}

class FuzzReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzReplay, SeedsAreReadOrRejectedCleanlyAndSomeLoad) {
  const Target* target = FindTarget(GetParam());
  ASSERT_NE(target, nullptr);
  const std::vector<fs::path> seeds = FilesIn(kFuzzDir / "corpus" / GetParam());
  ASSERT_GE(seeds.size(), 5u) << "too few seeds in " << (kFuzzDir / "corpus" / GetParam());
  std::size_t loaded = 0;
  std::size_t rejected = 0;
  for (const fs::path& seed : seeds) (Replay(*target, seed) ? loaded : rejected)++;
  EXPECT_GT(loaded, 0u) << "no seed loads";
  EXPECT_GT(rejected, 0u) << "no seed is rejected";
}

TEST_P(FuzzReplay, SavedCrashInputsAreReadOrRejectedCleanly) {
  const Target* target = FindTarget(GetParam());
  ASSERT_NE(target, nullptr);
  for (const fs::path& input : FilesIn(kFuzzDir / "regressions" / GetParam())) Replay(*target, input);
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzReplay, ::testing::ValuesIn(Split(IRL_FUZZ_TARGET_LIST)),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace irl::host::fuzz
