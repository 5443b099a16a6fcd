#pragma once
/// \file
/// The target's monotonic clock, for deadlines and timing. Host: std::chrono::steady_clock.
/// Cortex-M: the SysTick counter extended to 64 bits by its interrupt. And the core's cycle
/// counter, where the target has one (Cortex-M7: the DWT's CYCCNT).

#include <cstdint>

#include "irl/core/deadline.hpp"

namespace irl::platform {

/// The monotonic clock as the core's `Clock`.
[[nodiscard]] Clock MonotonicClock();

/// Nanoseconds since an arbitrary origin fixed at start-up.
[[nodiscard]] std::uint64_t NowNanoseconds();

/// Whether NowCycles() counts: true on a Cortex-M7 whose DWT has a cycle counter (the start-up
/// code enables it; a model without one, such as QEMU's, reads as absent); false on the host
/// and on Linux, whose programs time themselves with NowNanoseconds().
[[nodiscard]] bool HasCycleCounter();

/// Core clock cycles since start-up, the 32-bit CYCCNT extended to 64 bits by the SysTick
/// interrupt (which must not be masked for a whole counter period, 7 s at 600 MHz); 0 when
/// HasCycleCounter() is false.
[[nodiscard]] std::uint64_t NowCycles();

/// A deadline `seconds` from now on the monotonic clock (never, if seconds is +infinity).
[[nodiscard]] inline Deadline DeadlineAfterSeconds(double seconds) {
  return Deadline::AfterSeconds(MonotonicClock(), seconds);
}

/// Seconds elapsed since `start_ns` (a NowNanoseconds() reading).
[[nodiscard]] inline double SecondsSince(std::uint64_t start_ns) {
  return static_cast<double>(NowNanoseconds() - start_ns) * 1e-9;
}

}  // namespace irl::platform
