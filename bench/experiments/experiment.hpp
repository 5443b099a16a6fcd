#pragma once
/// \file
/// The shared layer of the experiment sweeps that reproduce the dissertation's figures (R1-R9 of
/// docs/gallery/README.md): a results file that gains one CSV row per finished trial and lets an
/// interrupted sweep resume, a runner that spreads trials over a two-thread pool, and the
/// command-line flags every sweep understands.
///
/// Results file. The first line is the header; every other line is one finished trial, keyed by
/// its experiment point (the values of the point columns), its trial index and its seed, which
/// are the first columns of the row. A row is written with one write(2) on a descriptor opened
/// with O_APPEND as soon as its trial finishes, so a sweep that is killed loses at most the
/// trials that were running. On start the file is read back: complete rows are kept and their
/// trials skipped; an incomplete last line (the process was killed in the middle of a write) and
/// any line with the wrong number of fields are cut out and their trials run again. The file is
/// locked (flock) while a sweep writes to it, so two sweeps cannot interleave rows.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <unordered_set>
#include <vector>

namespace irl::experiments {

/// One trial of a sweep: the experiment point it belongs to, its index there, and its seed.
struct TrialKey {
  std::vector<std::string> point;  ///< one value per point column
  int trial = 0;
  std::uint64_t seed = 0;

  /// The leading fields of the trial's row: the point values, the trial index and the seed.
  [[nodiscard]] std::vector<std::string> Fields() const;
  /// Fields() joined by commas: how the trial is recognised in an existing results file.
  [[nodiscard]] std::string Id() const;
};

/// What a sweep measures and how: its columns, its trials and the function that runs one.
struct Sweep {
  std::string name;                         ///< "r1"; the default file is <name>.csv
  std::string description;                  ///< one line, printed at the start
  std::vector<std::string> point_columns;   ///< columns that name an experiment point
  std::vector<std::string> result_columns;  ///< columns that a trial fills
  std::vector<TrialKey> trials;             ///< in the order they are started
  /// The settings that are not experiment points ("length=10;irl_star_start=zero"), written as
  /// the last column of every row; a file written under other settings is not resumed.
  std::string config;
  /// Runs one trial and returns its result fields, one per result column. Must not throw, and
  /// must be safe to call from two threads at once.
  std::function<std::vector<std::string>(const TrialKey&)> run;

  /// point_columns, "trial", "seed", result_columns, "config".
  [[nodiscard]] std::vector<std::string> Header() const;
};

/// The CSV that a sweep appends to; see the file comment. Not copyable.
class ResultsFile {
 public:
  ResultsFile() = default;
  ~ResultsFile();
  ResultsFile(const ResultsFile&) = delete;
  ResultsFile& operator=(const ResultsFile&) = delete;

  /// Opens `path` (creating it and its directory if needed), checks its header against
  /// `header`, reads the keys of the complete rows (their first `key_columns` fields), and cuts
  /// out incomplete or malformed lines. Returns an empty string on success, else what is wrong
  /// (another header, another sweep holding the lock, an I/O error).
  [[nodiscard]] std::string Open(const std::string& path, const std::vector<std::string>& header,
                                 std::size_t key_columns);

  /// True if a complete row with this key (TrialKey::Id) was in the file or has been appended.
  [[nodiscard]] bool Has(const std::string& key) const;

  /// Appends one row and records its key; thread-safe. Returns false on an I/O error.
  [[nodiscard]] bool Append(const std::vector<std::string>& fields);

  /// Complete rows read on Open (duplicates counted once).
  [[nodiscard]] std::size_t rows_at_open() const { return rows_at_open_; }
  /// Lines cut out on Open because they were incomplete, malformed or repeated a key.
  [[nodiscard]] std::size_t discarded_lines() const { return discarded_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// The distinct values of the last column among the rows read on Open.
  [[nodiscard]] const std::unordered_set<std::string>& last_column_values() const { return last_values_; }

 private:
  /// Opens `path` for appending and takes the lock; an error message or "".
  [[nodiscard]] std::string OpenLocked(const std::string& path);
  /// Closes the file (releasing the lock) and forgets what was read.
  void Close();

  int fd_ = -1;
  std::string path_;
  std::size_t key_columns_ = 0;
  std::size_t columns_ = 0;
  std::size_t rows_at_open_ = 0;
  std::size_t discarded_ = 0;
  mutable std::mutex mutex_;
  std::unordered_set<std::string> keys_;
  std::unordered_set<std::string> last_values_;
};

/// How RunSweep runs.
struct SweepOptions {
  std::string out;                 ///< the results file
  double max_seconds = std::numeric_limits<double>::infinity();  ///< start no trial after this
  int threads = 2;                 ///< workers in the pool
  int trial_delay_ms = 0;          ///< pause before each trial (to test interruption)
  bool progress = true;            ///< print a line to stderr every few finished trials
};

/// What RunSweep did.
struct SweepReport {
  std::size_t total = 0;      ///< trials in the sweep
  std::size_t skipped = 0;    ///< already in the file
  std::size_t ran = 0;        ///< finished and written now
  std::size_t remaining = 0;  ///< neither (the time limit came first, or a write failed)
  std::size_t discarded_lines = 0;
  double seconds = 0.0;
  bool write_failed = false;
};

/// Runs every trial of `sweep` that `options.out` does not hold yet, on a pool of
/// `options.threads` workers, appending a row per finished trial. Prints where it writes and a
/// summary to stdout. Returns 0 when every trial is in the file, 3 when the time limit left some
/// to a later run, 2 on bad input or an I/O error (`error` says which).
int RunSweep(const Sweep& sweep, const SweepOptions& options, SweepReport* report, std::string* error);

// ---------------------------------------------------------------------------------------------
// Formatting
// ---------------------------------------------------------------------------------------------

/// The shortest decimal that reads back as the same double; "nan", "inf" or "-inf" otherwise.
[[nodiscard]] std::string FormatDouble(double value);
[[nodiscard]] std::string FormatInt(long long value);

/// Splits a CSV line at commas (no quoting: the sweeps never write commas inside a field).
[[nodiscard]] std::vector<std::string> SplitCsvLine(const std::string& line);

// ---------------------------------------------------------------------------------------------
// Command-line flags
// ---------------------------------------------------------------------------------------------

/// Flags of the form --name value (or --name=value); --name alone for a boolean.
class Flags {
 public:
  /// Parses argv[first..argc) with CLI11. `booleans` lists the flags that take no value,
  /// `allowed` every other accepted flag (names without the leading dashes); `--name value` and
  /// `--name=value` both work, the last of a repeated flag counts. Returns CLI11's message for an
  /// unknown flag, a missing value or a stray argument, or "".
  [[nodiscard]] std::string Parse(int argc, char** argv, int first, const std::vector<std::string>& allowed,
                                  const std::vector<std::string>& booleans);

  [[nodiscard]] bool Has(const std::string& name) const { return values_.count(name) != 0; }
  [[nodiscard]] std::string String(const std::string& name, const std::string& fallback) const;
  /// The flag as an integer in [low, high], or `fallback` when absent; sets `error` when the
  /// value does not parse or is out of range.
  [[nodiscard]] long long Int(const std::string& name, long long fallback, long long low, long long high,
                              std::string* error) const;
  [[nodiscard]] double Double(const std::string& name, double fallback, double low, double high,
                              std::string* error) const;
  /// A comma-separated list of integers in [low, high], or `fallback` when absent.
  [[nodiscard]] std::vector<int> IntList(const std::string& name, const std::vector<int>& fallback, int low,
                                         int high, std::string* error) const;
  /// A comma-separated list of numbers in [low, high], or `fallback` when absent (the L2 weights
  /// of the l2 sweep).
  [[nodiscard]] std::vector<double> DoubleList(const std::string& name, const std::vector<double>& fallback,
                                               double low, double high, std::string* error) const;

 private:
  std::map<std::string, std::string> values_;
};

/// The flags that every sweep takes, in the order of --help.
inline const std::vector<std::string>& CommonValueFlags() {
  static const std::vector<std::string> flags = {"out", "trials", "max-seconds", "seed", "threads",
                                                 "trial-delay-ms", "points"};
  return flags;
}
inline const std::vector<std::string>& CommonBooleanFlags() {
  static const std::vector<std::string> flags = {"full", "help"};
  return flags;
}

/// The default directory of the results files (the build tree's experiments/ folder).
[[nodiscard]] std::string DefaultOutputDirectory();

}  // namespace irl::experiments
