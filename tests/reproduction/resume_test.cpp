// Every sweep killed in the middle and run again: no trial is repeated and none is lost. The sweep
// runs as a child process (the irl_experiment program), slowed down by --trial-delay-ms, and is
// killed with SIGKILL after it has written two rows; a torn last line, as a kill during a write
// leaves, is added by hand. Each sweep runs with the smallest settings that still give several
// trials, and a complete run of the same settings into another file says which trials there are.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "experiment.hpp"

extern char** environ;

namespace irl::experiments {
namespace {

#ifndef IRL_EXPERIMENT_PROGRAM
#error "IRL_EXPERIMENT_PROGRAM must name the irl_experiment program"
#endif

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Complete data lines (after the header).
std::vector<std::string> DataLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t begin = text.find('\n');
  if (begin == std::string::npos) return lines;
  ++begin;
  for (std::size_t end = text.find('\n', begin); end != std::string::npos; end = text.find('\n', begin)) {
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return lines;
}

/// Starts the program with `args`, its output going to `log`. Returns the pid or -1.
pid_t Start(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  std::string program = IRL_EXPERIMENT_PROGRAM;
  argv.push_back(program.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

/// Waits for the child and returns its exit status (-1 if it did not exit normally).
int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// One sweep with small settings: its flags (without --out and --trial-delay-ms), the number
/// of trials they give (points x trials per point, counted from the flags by hand), and the
/// pause before each trial of the run that is killed.
struct SweepCase {
  const char* name;
  std::vector<std::string> flags;
  std::size_t trials;
  int delay_ms = 40;
};

std::ostream& operator<<(std::ostream& out, const SweepCase& c) { return out << c.name; }

/// The leading fields of a row that identify its trial: the point columns, "trial" and "seed".
std::size_t KeyColumns(const std::string& text) {
  const std::vector<std::string> header = SplitCsvLine(text.substr(0, text.find('\n')));
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "trial") return i + 2;
  }
  return 0;
}

std::string Key(const std::vector<std::string>& fields, std::size_t columns) {
  std::string key;
  for (std::size_t i = 0; i < columns && i < fields.size(); ++i) key += (i > 0 ? "," : "") + fields[i];
  return key;
}

class KilledSweep : public ::testing::TestWithParam<SweepCase> {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("irl_resume_" + std::to_string(::getpid()) + "_" + GetParam().name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    csv_ = (dir_ / "results.csv").string();
    reference_ = (dir_ / "reference.csv").string();
    log_ = (dir_ / "log.txt").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<std::string> Args(const std::string& out, int delay_ms) const {
    std::vector<std::string> args = {GetParam().name};
    args.insert(args.end(), GetParam().flags.begin(), GetParam().flags.end());
    args.insert(args.end(), {"--out", out, "--trial-delay-ms", std::to_string(delay_ms)});
    return args;
  }

  std::filesystem::path dir_;
  std::string csv_;
  std::string reference_;
  std::string log_;
};

TEST_P(KilledSweep, RerunNeitherRepeatsNorLosesATrial) {
  const SweepCase& sweep = GetParam();
  // The trials these settings give, from a complete run.
  ASSERT_EQ(Wait(Start(Args(reference_, 0), log_)), 0) << ReadFile(log_);
  const std::string reference = ReadFile(reference_);
  const std::size_t key_columns = KeyColumns(reference);
  ASSERT_GE(key_columns, 3u) << reference;
  std::set<std::string> expected;
  for (const std::string& line : DataLines(reference)) expected.insert(Key(SplitCsvLine(line), key_columns));
  ASSERT_EQ(expected.size(), sweep.trials) << reference;
  ASSERT_EQ(DataLines(reference).size(), sweep.trials);

  const pid_t pid = Start(Args(csv_, sweep.delay_ms), log_);
  ASSERT_GT(pid, 0) << "cannot start " << IRL_EXPERIMENT_PROGRAM;
  // Kill it once it has written two rows (and long before it would finish: each trial waits
  // delay_ms first, and two run at a time).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::size_t rows = 0;
  while (std::chrono::steady_clock::now() < give_up) {
    rows = DataLines(ReadFile(csv_)).size();
    if (rows >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(rows, 2u) << ReadFile(log_);
  const std::string before = ReadFile(csv_);
  const std::vector<std::string> kept = DataLines(before);
  ASSERT_LT(kept.size(), sweep.trials) << "the sweep finished before it was killed";
  // What a kill in the middle of a write leaves: a row without its end. Use a trial that is
  // not in the file yet, so that the rerun must run it once and only once.
  std::set<std::string> seen;
  for (const std::string& line : kept) seen.insert(Key(SplitCsvLine(line), key_columns));
  std::string torn_key;
  for (const std::string& key : expected) {
    if (seen.count(key) == 0 && torn_key.empty()) torn_key = key;
  }
  ASSERT_FALSE(torn_key.empty());
  {
    std::ofstream out(csv_, std::ios::binary | std::ios::app);
    out << torn_key << ",ok,0.12";
  }

  ASSERT_EQ(Wait(Start(Args(csv_, 0), log_)), 0) << ReadFile(log_);
  const std::string after = ReadFile(csv_);
  // The rows written before the kill are untouched, byte for byte.
  const std::size_t header_end = before.find('\n') + 1;
  ASSERT_EQ(before.substr(0, header_end), reference.substr(0, reference.find('\n') + 1));
  std::string complete_before = before.substr(0, header_end);
  for (const std::string& line : kept) complete_before += line + "\n";
  EXPECT_EQ(after.compare(0, complete_before.size(), complete_before), 0);
  // Every trial exactly once, and no torn line left.
  const std::size_t columns = SplitCsvLine(after.substr(0, header_end - 1)).size();
  std::map<std::string, int> count;
  for (const std::string& line : DataLines(after)) {
    const std::vector<std::string> f = SplitCsvLine(line);
    ASSERT_EQ(f.size(), columns) << line;
    EXPECT_EQ(f[key_columns], "ok") << line;
    ++count[Key(f, key_columns)];
  }
  EXPECT_EQ(count.size(), sweep.trials);
  for (const auto& [key, n] : count) {
    EXPECT_EQ(n, 1) << key;
    EXPECT_EQ(expected.count(key), 1u) << key;
  }
  EXPECT_EQ(count.count(torn_key), 1u);
  EXPECT_EQ(after.back(), '\n');
  // The rerun says where it wrote and what it found.
  const std::string log = ReadFile(log_);
  EXPECT_NE(log.find("writing " + std::filesystem::absolute(csv_).string()), std::string::npos) << log;
  EXPECT_NE(log.find("1 incomplete lines cut out"), std::string::npos) << log;
  // A third run has nothing left to do.
  ASSERT_EQ(Wait(Start(Args(csv_, 0), log_)), 0);
  EXPECT_EQ(ReadFile(csv_), after);
}

// Every sweep of `irl_experiment --help`, each with the smallest settings that give several
// trials (at least six, four for the slow R7). The comments count them: points x trials.
INSTANTIATE_TEST_SUITE_P(
    EverySweep, KilledSweep,
    ::testing::Values(
        SweepCase{"r1", {"--points", "1,2,5", "--trials", "5"}, 15},  // 3 x 5
        SweepCase{"r2", {"--points", "0,1", "--trials", "3", "--trajectories", "2", "--length", "3"}, 6},  // 2 x 3
        // 3 learners x 2 trajectory counts x 1
        SweepCase{"r3", {"--points", "1,2", "--trials", "1", "--length", "2"}, 6},
        SweepCase{"r4", {"--points", "1,2", "--trials", "1", "--length", "2"}, 6},
        SweepCase{"r5", {"--points", "1,2", "--trials", "3", "--length", "2"}, 6},  // Hidden Data EM only: 2 x 3
        // 3 E-steps x 1 length x 1 trajectory count x 2
        SweepCase{"r6",
                  {"--points", "1", "--lengths", "2", "--methods", "hdem-enumerate,hdem-gibbs,hdem-exact",
                   "--em-iterations", "1", "--trials", "2"},
                  6},
        // 4 learners x 1; Hidden Data EM's trial takes seconds, so the others wait longer.
        SweepCase{"r7", {"--trials", "1", "--irl-star-evaluations", "10"}, 4, 150},
        // 2 M-steps x 2 points x 2
        SweepCase{"r8",
                  {"--points", "0,1", "--methods", "sgd,aeg", "--trajectories", "2", "--length", "3",
                   "--em-iterations", "1", "--sgd-iterations", "10", "--trials", "2"},
                  8},
        SweepCase{"r9",
                  {"--points", "2,3", "--methods", "sgd,aeg", "--trajectories", "2", "--em-iterations", "1",
                   "--sgd-iterations", "10", "--trials", "2"},
                  8},
        SweepCase{"r16", {"--trajectories", "1", "--length", "2", "--trials", "3"}, 6},  // 2 conditions x 3
        SweepCase{"r18", {"--trajectories", "1", "--length", "2", "--repeats", "1", "--trials", "2"}, 6},  // 3 x 2
        // 2 experts x (IRL* + 2 L2 weights x (MaxEnt, Hidden Data EM exact at 1 restart count, Gibbs)) x 1
        SweepCase{"l2",
                  {"--points", "0,0.01", "--restarts", "1", "--trajectories", "2", "--length", "3", "--trials", "1"},
                  14}),
    [](const ::testing::TestParamInfo<SweepCase>& info) { return std::string(info.param.name); });

/// The program's `--help` text ("" if it did not exit with status 0).
std::string HelpText() {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                                    ("irl_resume_help_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string log = (dir / "help.txt").string();
  const int status = Wait(Start({"--help"}, log));
  const std::string help = ReadFile(log);
  std::filesystem::remove_all(dir);
  return status == 0 ? help : std::string();
}

TEST(ExperimentProgram, ListsExactlyTheSweepsTestedHere) {
  const std::string help = HelpText();
  // The experiment list: lines "  rN  Fig. ..." (and "  l2  defaults ...") between
  // "experiments:" and "flags:".
  const std::size_t begin = help.find("experiments:\n");
  const std::size_t end = help.find("\nflags:");
  ASSERT_NE(begin, std::string::npos) << help;
  ASSERT_NE(end, std::string::npos) << help;
  const std::size_t list_begin = begin + std::string("experiments:\n").size();
  std::istringstream lines(help.substr(list_begin, end - list_begin));
  std::vector<std::string> listed;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string first;
    if (line.rfind("  ", 0) == 0 && words >> first) listed.push_back(first);
  }
  EXPECT_EQ(listed,
            (std::vector<std::string>{"r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "r16",
                                      "r18", "l2"}));
}

// Every flag that `--help` lists for a sweep is one the sweep accepts. Each is passed with the
// value "1", which may be a bad value for it (then the program exits 2 with a message about the
// value), but must never be reported as an unknown flag; --max-seconds 0 keeps a sweep whose
// values are all good from starting a trial.
TEST(ExperimentProgram, AcceptsEveryFlagItsHelpLists) {
  const std::string help = HelpText();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                                    ("irl_help_flags_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::size_t begin = help.find("experiment flags:\n");
  ASSERT_NE(begin, std::string::npos) << help;
  std::istringstream lines(help.substr(begin));
  int checked = 0;
  for (std::string line; std::getline(lines, line);) {
    // "  r8: --points K,K,... (occluded states), --methods ..."
    const std::size_t colon = line.find(':');
    if (line.rfind("  ", 0) != 0 || colon == std::string::npos) continue;
    const std::string sweep = line.substr(2, colon - 2);
    for (std::size_t at = line.find("--", colon); at != std::string::npos; at = line.find("--", at + 2)) {
      std::size_t stop = at + 2;
      while (stop < line.size() && (std::isalnum(static_cast<unsigned char>(line[stop])) || line[stop] == '-')) ++stop;
      const std::string flag = line.substr(at, stop - at);
      const std::string out = (dir / (sweep + ".csv")).string();
      const std::string run_log = (dir / "run.txt").string();
      std::filesystem::remove(run_log);
      const int status = Wait(Start({sweep, flag, "1", "--max-seconds", "0", "--out", out}, run_log));
      const std::string said = ReadFile(run_log);
      EXPECT_EQ(said.find("not expected"), std::string::npos) << sweep << " " << flag << ": " << said;
      EXPECT_TRUE(status == 0 || status == 2 || status == 3) << sweep << " " << flag << ": exit " << status;
      ++checked;
    }
  }
  std::filesystem::remove_all(dir);
  // r1 3, r2 4, r3 3, r4 3, r5 2, r6 7, r7 3, r8 8, r9 7, r10 7, r11 7, r12 8, r16 4, r18 3, l2 5
  // (r10 to r12 name --threads in their help besides --learner-threads).
  EXPECT_EQ(checked, 74);
}

class FlagChecks : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) / ("irl_flags_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    csv_ = (dir_ / "r1.csv").string();
    log_ = (dir_ / "log.txt").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
  std::string csv_;
  std::string log_;
};

TEST_F(FlagChecks, NamesAreAcceptedInTheIrlProgramsSpellingToo) {
  // "time-indexed" and "sgd-approx" as `irl learn` and the CSV spell them, "time_indexed" as older files do.
  // --max-seconds 0 starts no trial, so a sweep that accepts them exits with status 3.
  for (const std::string policy : {"time-indexed", "time_indexed"}) {
    SCOPED_TRACE(policy);
    std::filesystem::remove(csv_);
    EXPECT_EQ(Wait(Start({"r9", "--sgd-policy", policy, "--methods", "sgd-approx,sgd_empirical", "--max-seconds", "0",
                          "--out", csv_},
                         log_)),
              3)
        << ReadFile(log_);
  }
  EXPECT_EQ(Wait(Start({"r9", "--sgd-policy", "time=indexed", "--out", csv_}, log_)), 2);
}

TEST_F(FlagChecks, ProgramRejectsBadFlagsWithStatusTwo) {
  EXPECT_EQ(Wait(Start({"r1", "--trials", "zero", "--out", csv_}, log_)), 2);
  EXPECT_EQ(Wait(Start({"r99"}, log_)), 2);
  EXPECT_EQ(Wait(Start({"r1", "--no-such-flag", "1"}, log_)), 2);
  // A flag of another sweep is refused, not ignored: --sgd-policy is r8's and r9's.
  EXPECT_EQ(Wait(Start({"r1", "--sgd-policy", "stationary", "--out", csv_}, log_)), 2);
  EXPECT_NE(ReadFile(log_).find("--sgd-policy"), std::string::npos) << ReadFile(log_);
  EXPECT_FALSE(std::filesystem::exists(csv_));
}

}  // namespace
}  // namespace irl::experiments
