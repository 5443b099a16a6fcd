#pragma once
/// \file
/// Time limits for long solves, without the core knowing where time comes from.
///
/// The core does no I/O and reads no hardware, so a clock is a plain function pointer that the
/// platform layer supplies (`irl::platform::MonotonicClock()`): std::chrono on a host, the SysTick
/// counter on a Cortex-M. A default-constructed `Deadline` never expires.

#include <cstdint>

namespace irl {

/// A monotonic clock: `now(context)` returns nanoseconds since an arbitrary fixed origin.
struct Clock {
  std::uint64_t (*now)(const void* context) = nullptr;
  const void* context = nullptr;

  [[nodiscard]] std::uint64_t NowNanoseconds() const { return now == nullptr ? 0 : now(context); }
  [[nodiscard]] bool valid() const { return now != nullptr; }
};

/// A point in time after which a solve stops and returns its best answer so far.
class Deadline {
 public:
  /// Never expires.
  constexpr Deadline() = default;

  /// Expires `nanoseconds` after the clock's current reading.
  static Deadline After(const Clock& clock, std::uint64_t nanoseconds) {
    Deadline d;
    d.clock_ = clock;
    const std::uint64_t now = clock.NowNanoseconds();
    d.limit_ = (nanoseconds > UINT64_MAX - now) ? UINT64_MAX : now + nanoseconds;
    return d;
  }

  /// Expires `seconds` after now; a negative or NaN value expires at once, a huge one never.
  static Deadline AfterSeconds(const Clock& clock, double seconds) {
    if (!(seconds > 0.0)) return After(clock, 0);
    if (seconds >= 1.0e9) return After(clock, UINT64_MAX);
    return After(clock, static_cast<std::uint64_t>(seconds * 1.0e9));
  }

  /// Never expires, but reads `clock` at every check: for a clock that does something when it is
  /// read, such as a progress line during a solve that has no time limit.
  static Deadline Watching(const Clock& clock) {
    Deadline d;
    d.clock_ = clock;
    d.watching_ = true;
    return d;
  }

  /// True once the clock has reached the limit. A deadline without a clock never expires.
  [[nodiscard]] bool Expired() const {
    if (!clock_.valid()) return false;
    if (limit_ == UINT64_MAX) {
      if (watching_) (void)clock_.NowNanoseconds();
      return false;
    }
    return clock_.NowNanoseconds() >= limit_;
  }

  /// Whether this deadline can ever expire.
  [[nodiscard]] bool bounded() const { return clock_.valid() && limit_ != UINT64_MAX; }

  /// Whether Expired() reads the clock (bounded, or made by Watching).
  [[nodiscard]] bool watched() const { return clock_.valid() && (watching_ || limit_ != UINT64_MAX); }

  [[nodiscard]] const Clock& clock() const { return clock_; }

 private:
  Clock clock_{};
  std::uint64_t limit_ = UINT64_MAX;
  bool watching_ = false;
};

}  // namespace irl
