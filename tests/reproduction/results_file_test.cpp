// The results file and the sweep runner of bench/experiments: one row per finished trial, and a
// rerun that skips what is there and redoes what was cut off.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "experiment.hpp"

namespace irl::experiments {
namespace {

std::string TempPath(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("irl_results_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  std::filesystem::remove(path);
  return path.string();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

const std::vector<std::string> kHeader = {"n", "trial", "seed", "value", "config"};
constexpr std::size_t kKeyColumns = 3;

TEST(ResultsFile, StartsANewFileWithItsHeaderAndAppendsOneLinePerRow) {
  const std::string path = TempPath("new.csv");
  {
    ResultsFile file;
    ASSERT_EQ(file.Open(path, kHeader, kKeyColumns), "");
    EXPECT_EQ(file.rows_at_open(), 0u);
    ASSERT_TRUE(file.Append({"1", "0", "7", "0.5", "c"}));
    ASSERT_TRUE(file.Append({"2", "0", "7", "0.25", "c"}));
    EXPECT_TRUE(file.Has("1,0,7"));
    EXPECT_FALSE(file.Has("1,1,8"));
    // Rows reach the file as they are appended, not when it is closed.
    EXPECT_EQ(ReadFile(path), "n,trial,seed,value,config\n1,0,7,0.5,c\n2,0,7,0.25,c\n");
    EXPECT_FALSE(file.Append({"too", "few"}));
  }
  ResultsFile again;
  ASSERT_EQ(again.Open(path, kHeader, kKeyColumns), "");
  EXPECT_EQ(again.rows_at_open(), 2u);
  EXPECT_TRUE(again.Has("2,0,7"));
  EXPECT_EQ(again.last_column_values(), (std::unordered_set<std::string>{"c"}));
}

TEST(ResultsFile, CutsOffAnIncompleteLastLineSoThatItsTrialIsRunAgain) {
  const std::string path = TempPath("torn.csv");
  WriteFile(path, "n,trial,seed,value,config\n1,0,7,0.5,c\n2,0,7,0.2");
  ResultsFile file;
  ASSERT_EQ(file.Open(path, kHeader, kKeyColumns), "");
  EXPECT_EQ(file.rows_at_open(), 1u);
  EXPECT_EQ(file.discarded_lines(), 1u);
  EXPECT_FALSE(file.Has("2,0,7"));
  EXPECT_EQ(ReadFile(path), "n,trial,seed,value,config\n1,0,7,0.5,c\n");
  ASSERT_TRUE(file.Append({"2", "0", "7", "0.25", "c"}));
  EXPECT_EQ(ReadFile(path), "n,trial,seed,value,config\n1,0,7,0.5,c\n2,0,7,0.25,c\n");
}

TEST(ResultsFile, DropsMalformedAndRepeatedLinesButKeepsTheRowsAfterThem) {
  const std::string path = TempPath("broken.csv");
  WriteFile(path,
            "n,trial,seed,value,config\n1,0,7,0.5,c\n1,0,7,0.9,c\nbroken,line\n2,0,7,0.25,c\n");
  ResultsFile file;
  ASSERT_EQ(file.Open(path, kHeader, kKeyColumns), "");
  EXPECT_EQ(file.rows_at_open(), 2u);
  EXPECT_EQ(file.discarded_lines(), 2u);
  EXPECT_EQ(ReadFile(path), "n,trial,seed,value,config\n1,0,7,0.5,c\n2,0,7,0.25,c\n");
  ASSERT_TRUE(file.Append({"3", "0", "7", "0.125", "c"}));
  EXPECT_EQ(ReadFile(path), "n,trial,seed,value,config\n1,0,7,0.5,c\n2,0,7,0.25,c\n3,0,7,0.125,c\n");
}

TEST(ResultsFile, RefusesAFileOfAnotherSweepAndASecondWriter) {
  const std::string path = TempPath("other.csv");
  WriteFile(path, "a,b,c\n1,2,3\n");
  ResultsFile file;
  const std::string error = file.Open(path, kHeader, kKeyColumns);
  EXPECT_NE(error.find("another sweep's results"), std::string::npos) << error;
  EXPECT_EQ(ReadFile(path), "a,b,c\n1,2,3\n");

  const std::string shared = TempPath("shared.csv");
  ResultsFile first;
  ASSERT_EQ(first.Open(shared, kHeader, kKeyColumns), "");
  ResultsFile second;
  const std::string locked = second.Open(shared, kHeader, kKeyColumns);
  EXPECT_NE(locked.find("locked"), std::string::npos) << locked;
}

/// A sweep of 3 points x `trials` whose trials count how often they run.
Sweep CountingSweep(int trials, std::atomic<int>* runs) {
  Sweep sweep;
  sweep.name = "toy";
  sweep.description = "a toy sweep";
  sweep.point_columns = {"n"};
  sweep.result_columns = {"status", "square"};
  sweep.config = "toy=1";
  for (int t = 0; t < trials; ++t) {
    for (const int n : {1, 2, 3}) sweep.trials.push_back(TrialKey{{std::to_string(n)}, t, 100u + static_cast<unsigned>(t)});
  }
  sweep.run = [runs](const TrialKey& key) {
    ++*runs;
    const int n = std::stoi(key.point[0]);
    return std::vector<std::string>{"ok", std::to_string(n * n)};
  };
  return sweep;
}

TEST(RunSweep, RunsEveryTrialOnceAndARerunRunsNothing) {
  const std::string path = TempPath("toy.csv");
  std::atomic<int> runs{0};
  const Sweep sweep = CountingSweep(4, &runs);
  SweepOptions options;
  options.out = path;
  options.progress = false;
  SweepReport report;
  std::string error;
  ASSERT_EQ(RunSweep(sweep, options, &report, &error), 0) << error;
  EXPECT_EQ(report.ran, 12u);
  EXPECT_EQ(runs.load(), 12);
  ASSERT_EQ(RunSweep(sweep, options, &report, &error), 0) << error;
  EXPECT_EQ(report.ran, 0u);
  EXPECT_EQ(report.skipped, 12u);
  EXPECT_EQ(runs.load(), 12);
  // Header plus 12 distinct rows, each ending in the config.
  std::istringstream lines(ReadFile(path));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "n,trial,seed,status,square,config");
  std::set<std::string> keys;
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    const std::vector<std::string> fields = SplitCsvLine(line);
    ASSERT_EQ(fields.size(), 6u) << line;
    EXPECT_EQ(fields[5], "toy=1");
    keys.insert(fields[0] + "," + fields[1] + "," + fields[2]);
  }
  EXPECT_EQ(rows, 12);
  EXPECT_EQ(keys.size(), 12u);
}

TEST(RunSweep, StopsStartingTrialsAtTheTimeLimitAndResumesLater) {
  const std::string path = TempPath("limited.csv");
  std::atomic<int> runs{0};
  const Sweep sweep = CountingSweep(4, &runs);
  SweepOptions options;
  options.out = path;
  options.progress = false;
  options.max_seconds = 0.0;
  SweepReport report;
  std::string error;
  EXPECT_EQ(RunSweep(sweep, options, &report, &error), 3);
  EXPECT_EQ(report.ran, 0u);
  EXPECT_EQ(report.remaining, 12u);
  options.max_seconds = 1e9;
  EXPECT_EQ(RunSweep(sweep, options, &report, &error), 0) << error;
  EXPECT_EQ(report.ran, 12u);
}

TEST(RunSweep, RefusesToResumeAFileWrittenUnderOtherSettings) {
  const std::string path = TempPath("settings.csv");
  std::atomic<int> runs{0};
  Sweep sweep = CountingSweep(1, &runs);
  SweepOptions options;
  options.out = path;
  options.progress = false;
  std::string error;
  ASSERT_EQ(RunSweep(sweep, options, nullptr, &error), 0) << error;
  sweep.config = "toy=2";
  EXPECT_EQ(RunSweep(sweep, options, nullptr, &error), 2);
  EXPECT_NE(error.find("other settings"), std::string::npos) << error;
  EXPECT_EQ(runs.load(), 3);
}

TEST(Flags, ParsesValuesListsAndBooleansAndRejectsWhatItDoesNotKnow) {
  const char* argv[] = {"prog", "r1", "--trials", "5", "--points=1,2,3", "--full", "--max-seconds", "2.5"};
  Flags flags;
  ASSERT_EQ(flags.Parse(8, const_cast<char**>(argv), 2, {"trials", "points", "max-seconds"}, {"full"}), "");
  std::string error;
  EXPECT_EQ(flags.Int("trials", 1, 1, 10, &error), 5);
  EXPECT_EQ(flags.IntList("points", {}, 0, 10, &error), (std::vector<int>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(flags.Double("max-seconds", 0.0, 0.0, 10.0, &error), 2.5);
  EXPECT_TRUE(flags.Has("full"));
  EXPECT_EQ(error, "");
  EXPECT_EQ(flags.Int("trials", 1, 6, 10, &error), 1);
  EXPECT_NE(error.find("--trials"), std::string::npos);
  const char* weights[] = {"prog", "l2", "--points", "0,1e-4,0.03"};
  Flags listed;
  ASSERT_EQ(listed.Parse(4, const_cast<char**>(weights), 2, {"points"}, {}), "");
  error.clear();
  EXPECT_EQ(listed.DoubleList("points", {}, 0.0, 1.0, &error), (std::vector<double>{0.0, 1e-4, 0.03}));
  EXPECT_EQ(error, "");
  EXPECT_EQ(listed.DoubleList("points", {0.5}, 0.0, 0.01, &error), (std::vector<double>{0.5}));
  EXPECT_NE(error.find("--points"), std::string::npos);
  const char* unknown[] = {"prog", "r1", "--tirals", "5"};
  Flags bad;
  EXPECT_NE(bad.Parse(4, const_cast<char**>(unknown), 2, {"trials"}, {}).find("--tirals"), std::string::npos);
  const char* missing[] = {"prog", "r1", "--trials"};
  Flags short_of_a_value;
  EXPECT_NE(short_of_a_value.Parse(3, const_cast<char**>(missing), 2, {"trials"}, {}), "");
  const char* stray[] = {"prog", "r1", "5"};
  Flags positional;
  EXPECT_NE(positional.Parse(3, const_cast<char**>(stray), 2, {"trials"}, {}), "");
}

}  // namespace
}  // namespace irl::experiments
