#pragma once
// Progress lines on standard error for the subcommands that can run for more than a second
// (learn, learn-transitions, sample). Results stay on standard output; --quiet silences
// standard error except for errors.
//
// Two sources feed the lines. The tool reports between the calls it makes (a chunk of sampled
// trajectories, a stage of learn-transitions) and, for Hidden Data EM with the aeg or lbfgs
// M-step, from an MStepHook that wraps the M-step (one line per EM iteration at most). Inside a
// single long core call with no hook (MaxEnt, IRL*, the SGD M-steps, the feature programs) the
// line comes from the solver's Deadline: its Clock is a function pointer that the solver reads
// at every iteration, so the tool gives it a clock that prints a "still running" line when one
// is due. Either way at most one line per interval (default 1 s) is printed.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <utility>

#include "irl/core/deadline.hpp"
#include "irl/platform/clock.hpp"

namespace irl::tools {

/// A number for a progress line: three significant digits.
inline std::string Short(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

class Progress {
 public:
  /// `command` names the subcommand in every line ("learn"); `interval_seconds` is the least
  /// time between two progress lines (0: a line at every report).
  Progress(std::string command, bool quiet, double interval_seconds)
      : command_(std::move(command)),
        quiet_(quiet),
        interval_ns_(interval_seconds > 0.0 ? static_cast<std::uint64_t>(interval_seconds * 1e9) : 0),
        start_ns_(platform::NowNanoseconds()),
        last_ns_(start_ns_) {}

  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  [[nodiscard]] bool quiet() const { return quiet_; }

  /// Seconds since the command started.
  [[nodiscard]] double Seconds() const { return platform::SecondsSince(start_ns_); }

  /// Whether a progress line may be printed now.
  [[nodiscard]] bool Due() const { return !quiet_ && platform::NowNanoseconds() - last_ns_ >= interval_ns_; }

  /// Prints "irl COMMAND: TEXT (T s)" if a line is due.
  void Report(const std::string& text) {
    if (Due()) Print(text.c_str());
  }

  /// Prints "irl COMMAND: TEXT" unless quiet: the one-line summary at the end of a command.
  void Summary(const std::string& text) const {
    if (!quiet_) std::cerr << "irl " << command_ << ": " << text << "\n";
  }

  /// What the "still running" line of Watch() says; the text must outlive the solve.
  void SetActivity(const char* activity) { activity_ = activity; }

  /// When other reports come regularly (one per EM iteration), the "still running" line waits
  /// `factor` times as long, so that it only fills the gaps of a slow iteration.
  void SetHeartbeatFactor(std::uint64_t factor) { heartbeat_factor_ = factor > 0 ? factor : 1; }

  /// A deadline for a core solver: `max_seconds` from now (0: none) on a clock that prints the
  /// activity line when one is due, and at most once a second. With --quiet, the plain platform
  /// deadline.
  [[nodiscard]] Deadline Watch(double max_seconds) {
    if (quiet_) return max_seconds > 0.0 ? platform::DeadlineAfterSeconds(max_seconds) : Deadline{};
    const Clock clock{&Progress::Tick, this};
    return max_seconds > 0.0 ? Deadline::AfterSeconds(clock, max_seconds) : Deadline::Watching(clock);
  }

 private:
  void Print(const char* text) {
    last_ns_ = platform::NowNanoseconds();
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f", static_cast<double>(last_ns_ - start_ns_) * 1e-9);
    std::cerr << "irl " << command_ << ": " << text << " (" << seconds << " s)\n";
  }

  /// A solver reads its deadline at every iteration: the "still running" line comes at most once
  /// a second even when every other report prints (--progress-interval 0).
  static constexpr std::uint64_t kHeartbeatNs = 1'000'000'000ULL;

  /// The Clock of Watch(): the platform clock, printing the activity line when one is due.
  static std::uint64_t Tick(const void* context) {
    // The Clock's context is const void*, as the core passes it through; the object is not const.
    auto* self = const_cast<Progress*>(static_cast<const Progress*>(context));
    const std::uint64_t now = platform::NowNanoseconds();
    const std::uint64_t wait = std::max(self->interval_ns_, kHeartbeatNs) * self->heartbeat_factor_;
    if (!self->quiet_ && now - self->last_ns_ >= wait) {
      self->Print(self->activity_);
    }
    return now;
  }

  std::string command_;
  bool quiet_;
  std::uint64_t interval_ns_;
  std::uint64_t start_ns_;
  std::uint64_t last_ns_;
  const char* activity_ = "running";
  std::uint64_t heartbeat_factor_ = 1;
};

}  // namespace irl::tools
