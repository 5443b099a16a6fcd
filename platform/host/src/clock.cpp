#include "irl/platform/clock.hpp"

#include <chrono>

namespace irl::platform {

std::uint64_t NowNanoseconds() {
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count());
}

namespace {
std::uint64_t ReadClock(const void* /*context*/) { return NowNanoseconds(); }
}  // namespace

Clock MonotonicClock() { return Clock{&ReadClock, nullptr}; }

bool HasCycleCounter() { return false; }

std::uint64_t NowCycles() { return 0; }

}  // namespace irl::platform
