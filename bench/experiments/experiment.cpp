#include "experiment.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <thread>

#include <CLI/CLI.hpp>

#include "irl/host/thread_pool.hpp"

#ifndef IRL_EXPERIMENTS_OUTPUT_DIR
#define IRL_EXPERIMENTS_OUTPUT_DIR "experiments"
#endif

namespace irl::experiments {

namespace {

std::string Join(const std::vector<std::string>& fields, std::size_t count) {
  std::string out;
  for (std::size_t i = 0; i < count && i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += fields[i];
  }
  return out;
}

std::string SystemError(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

bool WriteAll(int fd, const std::string& text) {
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

bool ReadAll(int fd, std::string* text) {
  text->clear();
  char buffer[1 << 16];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, offset);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) return true;
    text->append(buffer, static_cast<std::size_t>(n));
    offset += n;
  }
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<std::string> TrialKey::Fields() const {
  std::vector<std::string> fields = point;
  fields.push_back(FormatInt(trial));
  fields.push_back(std::to_string(seed));
  return fields;
}

std::string TrialKey::Id() const {
  const std::vector<std::string> fields = Fields();
  return Join(fields, fields.size());
}

std::vector<std::string> Sweep::Header() const {
  std::vector<std::string> header = point_columns;
  header.emplace_back("trial");
  header.emplace_back("seed");
  header.insert(header.end(), result_columns.begin(), result_columns.end());
  header.emplace_back("config");
  return header;
}

// ---------------------------------------------------------------------------------------------

ResultsFile::~ResultsFile() { Close(); }

std::string ResultsFile::Open(const std::string& path, const std::vector<std::string>& header,
                              std::size_t key_columns) {
  Close();
  path_ = path;
  key_columns_ = key_columns;
  columns_ = header.size();
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) return "cannot create directory " + parent.string() + ": " + ec.message();
  }
  // Every failure below closes the file again, releasing the lock.
  auto fail = [this](std::string message) {
    Close();
    return message;
  };
  std::string problem = OpenLocked(path);
  if (!problem.empty()) return fail(problem);
  std::string text;
  if (!ReadAll(fd_, &text)) return fail(SystemError("cannot read", path));
  const std::string header_line = Join(header, header.size()) + "\n";
  const std::size_t first_newline = text.find('\n');
  if (text.empty() || first_newline == std::string::npos) {
    // A new file, or one killed while its header was written: start it afresh.
    if (::ftruncate(fd_, 0) != 0 || !WriteAll(fd_, header_line)) return fail(SystemError("cannot write", path));
    return "";
  }
  if (text.compare(0, first_newline + 1, header_line) != 0) {
    return fail(path + " holds another sweep's results (its header is \"" + text.substr(0, first_newline) +
                "\", expected \"" + header_line.substr(0, header_line.size() - 1) + "\"); move it away or pass --out");
  }
  // Complete, well-formed rows with a key not seen before are kept; the rest is cut out.
  std::string kept;
  std::size_t good_prefix_end = first_newline + 1;  // end of the rows before the first bad line
  bool bad_seen = false;
  bool good_after_bad = false;
  std::size_t begin = first_newline + 1;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    bool good = end != std::string::npos;
    if (good) {
      const std::vector<std::string> fields = SplitCsvLine(text.substr(begin, end - begin));
      good = fields.size() == columns_ && keys_.insert(Join(fields, key_columns_)).second;
      if (good) last_values_.insert(fields.back());
    }
    const std::size_t next = end == std::string::npos ? text.size() : end + 1;
    if (good) {
      kept.append(text, begin, next - begin);
      good_after_bad = good_after_bad || bad_seen;
      if (!bad_seen) good_prefix_end = next;
      ++rows_at_open_;
    } else {
      ++discarded_;
      bad_seen = true;
    }
    begin = next;
  }
  if (!bad_seen) return "";
  if (!good_after_bad) {
    // Only the tail is bad (the usual case: a kill in the middle of a write): cut it off.
    if (::ftruncate(fd_, static_cast<off_t>(good_prefix_end)) != 0) return fail(SystemError("cannot truncate", path));
    return "";
  }
  // A bad line in the middle: write the kept rows to a new file, put it in place and append to
  // that one (the keys read above describe it exactly).
  const std::string temporary = path + ".rewrite";
  const int out = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) return fail(SystemError("cannot open", temporary));
  const bool written = WriteAll(out, header_line + kept) && ::fsync(out) == 0;
  ::close(out);
  if (!written) return fail(SystemError("cannot write", temporary));
  if (std::rename(temporary.c_str(), path.c_str()) != 0) return fail(SystemError("cannot replace", path));
  ::close(fd_);
  fd_ = -1;
  problem = OpenLocked(path);
  return problem.empty() ? "" : fail(problem);
}

std::string ResultsFile::OpenLocked(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) return SystemError("cannot open", path);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) return "another sweep is writing " + path + " (it is locked)";
  return "";
}

void ResultsFile::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) ::close(fd_);  // also releases the lock
  fd_ = -1;
  rows_at_open_ = 0;
  discarded_ = 0;
  keys_.clear();
  last_values_.clear();
}

bool ResultsFile::Has(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return keys_.count(key) != 0;
}

bool ResultsFile::Append(const std::vector<std::string>& fields) {
  const std::string line = Join(fields, fields.size()) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ < 0 || fields.size() != columns_ || !WriteAll(fd_, line)) return false;
  keys_.insert(Join(fields, key_columns_));
  return true;
}

// ---------------------------------------------------------------------------------------------

int RunSweep(const Sweep& sweep, const SweepOptions& options, SweepReport* report, std::string* error) {
  SweepReport local;
  SweepReport& r = report != nullptr ? *report : local;
  r = SweepReport{};
  r.total = sweep.trials.size();
  const auto start = std::chrono::steady_clock::now();
  ResultsFile file;
  const std::size_t key_columns = sweep.point_columns.size() + 2;
  const std::string problem = file.Open(options.out, sweep.Header(), key_columns);
  if (!problem.empty()) {
    if (error != nullptr) *error = problem;
    return 2;
  }
  for (const std::string& config : file.last_column_values()) {
    if (config != sweep.config) {
      if (error != nullptr) {
        *error = options.out + " holds results of other settings (\"" + config + "\", now \"" + sweep.config +
                 "\"); move it away or pass --out";
      }
      return 2;
    }
  }
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(options.out, ec);
  const std::string shown = ec ? options.out : absolute.string();
  r.discarded_lines = file.discarded_lines();
  std::printf("%s: %s\n", sweep.name.c_str(), sweep.description.c_str());
  std::printf("%s: writing %s (%zu trials, %zu already there", sweep.name.c_str(), shown.c_str(), r.total,
              file.rows_at_open());
  if (file.discarded_lines() > 0) std::printf(", %zu incomplete lines cut out", file.discarded_lines());
  std::printf(")\n");
  std::fflush(stdout);

  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < sweep.trials.size(); ++i) {
    if (!file.Has(sweep.trials[i].Id())) pending.push_back(i);
  }
  r.skipped = r.total - pending.size();
  std::atomic<std::size_t> ran{0};
  std::atomic<bool> stop{false};
  std::atomic<bool> write_failed{false};
  std::mutex print_mutex;
  auto last_print = std::chrono::steady_clock::now();
  {
    host::ThreadPool pool(static_cast<std::size_t>(options.threads > 0 ? options.threads : 1));
    for (const std::size_t index : pending) {
      pool.Submit([&, index] {
        if (stop.load() || SecondsSince(start) >= options.max_seconds) return;
        if (options.trial_delay_ms > 0) {
          std::this_thread::sleep_for(std::chrono::milliseconds(options.trial_delay_ms));
        }
        const TrialKey& key = sweep.trials[index];
        std::vector<std::string> row = key.Fields();
        const std::vector<std::string> result = sweep.run(key);
        if (result.size() != sweep.result_columns.size()) {
          std::fprintf(stderr, "%s: trial %s returned %zu fields for %zu columns\n", sweep.name.c_str(),
                       key.Id().c_str(), result.size(), sweep.result_columns.size());
          std::abort();
        }
        row.insert(row.end(), result.begin(), result.end());
        row.push_back(sweep.config);
        if (!file.Append(row)) {
          write_failed = true;
          stop = true;
          return;
        }
        const std::size_t done = ++ran;
        if (options.progress) {
          std::lock_guard<std::mutex> lock(print_mutex);
          const auto now = std::chrono::steady_clock::now();
          if (done == pending.size() || std::chrono::duration<double>(now - last_print).count() > 5.0) {
            last_print = now;
            std::fprintf(stderr, "[%s] %zu/%zu trials, %.1f s\n", sweep.name.c_str(), done, pending.size(),
                         SecondsSince(start));
          }
        }
      });
    }
    pool.Wait();
  }
  r.ran = ran.load();
  r.remaining = pending.size() - r.ran;
  r.seconds = SecondsSince(start);
  r.write_failed = write_failed.load();
  if (r.write_failed) {
    if (error != nullptr) *error = "cannot append to " + shown + ": " + std::strerror(errno);
    return 2;
  }
  std::printf("%s: wrote %zu rows to %s in %.1f s", sweep.name.c_str(), r.ran, shown.c_str(), r.seconds);
  if (r.skipped > 0) std::printf(" (%zu trials were already there)", r.skipped);
  std::printf("\n");
  if (r.remaining > 0) {
    std::printf("%s: time limit reached with %zu trials left; run the same command again to resume\n",
                sweep.name.c_str(), r.remaining);
  }
  std::fflush(stdout);
  return r.remaining > 0 ? 3 : 0;
}

// ---------------------------------------------------------------------------------------------

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string FormatInt(long long value) { return std::to_string(value); }

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string::npos) {
      fields.push_back(line.substr(begin));
      return fields;
    }
    fields.push_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
}

// ---------------------------------------------------------------------------------------------

std::string Flags::Parse(int argc, char** argv, int first, const std::vector<std::string>& allowed,
                         const std::vector<std::string>& booleans) {
  // CLI11 does the parsing (--name value, --name=value, unknown and missing values); the typed
  // getters below check the values' ranges, as each sweep knows them.
  CLI::App app;
  app.allow_extras(false);
  app.set_help_flag();  // --help is one of `booleans` when the caller takes it
  for (const std::string& name : allowed) {
    app.add_option_function<std::string>("--" + name, [this, name](const std::string& v) { values_[name] = v; })
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  }
  for (const std::string& name : booleans) {
    app.add_flag_callback("--" + name, [this, name] { values_[name] = "1"; });
  }
  if (first < 1 || first > argc) return "the arguments end before the flags";
  try {
    app.parse(argc - first + 1, argv + first - 1);  // CLI11 skips the first, here the experiment's name
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

std::string Flags::String(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

long long Flags::Int(const std::string& name, long long fallback, long long low, long long high,
                     std::string* error) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  long long value = 0;
  const std::string& text = it->second;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || value < low || value > high) {
    if (error != nullptr && error->empty()) {
      *error = "--" + name + " must be an integer from " + std::to_string(low) + " to " + std::to_string(high) +
               ", not \"" + text + "\"";
    }
    return fallback;
  }
  return value;
}

double Flags::Double(const std::string& name, double fallback, double low, double high, std::string* error) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const std::string& text = it->second;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !(value >= low && value <= high)) {
    if (error != nullptr && error->empty()) {
      *error = "--" + name + " must be a number from " + FormatDouble(low) + " to " + FormatDouble(high) +
               ", not \"" + text + "\"";
    }
    return fallback;
  }
  return value;
}

std::vector<int> Flags::IntList(const std::string& name, const std::vector<int>& fallback, int low, int high,
                                std::string* error) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  std::vector<int> values;
  for (const std::string& item : SplitCsvLine(it->second)) {
    int value = 0;
    const auto result = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || result.ec != std::errc() || result.ptr != item.data() + item.size() || value < low ||
        value > high) {
      if (error != nullptr && error->empty()) {
        *error = "--" + name + " must be a comma-separated list of integers from " + std::to_string(low) + " to " +
                 std::to_string(high) + ", not \"" + it->second + "\"";
      }
      return fallback;
    }
    values.push_back(value);
  }
  return values;
}

std::vector<double> Flags::DoubleList(const std::string& name, const std::vector<double>& fallback, double low,
                                      double high, std::string* error) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  std::vector<double> values;
  for (const std::string& item : SplitCsvLine(it->second)) {
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !(value >= low && value <= high)) {
      if (error != nullptr && error->empty()) {
        *error = "--" + name + " must be a comma-separated list of numbers from " + FormatDouble(low) + " to " +
                 FormatDouble(high) + ", not \"" + it->second + "\"";
      }
      return fallback;
    }
    values.push_back(value);
  }
  return values;
}

std::string DefaultOutputDirectory() { return IRL_EXPERIMENTS_OUTPUT_DIR; }

}  // namespace irl::experiments
