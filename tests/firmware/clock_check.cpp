// Checks the Cortex-M7 monotonic clock under QEMU: readings never go backwards, also across
// SysTick periods, and 500 ms by the SysTick clock take about 500 ms of the host's real time
// (SYS_ELAPSED), which catches a wrong core clock frequency or a lost SysTick interrupt. Where
// the core has a cycle counter (the DWT's CYCCNT; QEMU models none, so under QEMU this part
// only checks that an absent one reads 0), the counter is preset a million cycles short of its
// 32-bit wrap, so that the 500 ms cross it; their cycles must be about 500 ms of the core clock,
// and cycle readings must never go backwards.
// Prints "clock: ok" and returns 0, or prints "clock: FAILED ..." and returns 1.
#include <cstdint>

#include "irl/core/text.hpp"
#include "irl/platform/baremetal/mps2_an500.hpp"
#include "irl/platform/baremetal/semihosting.hpp"
#include "irl/platform/clock.hpp"
#include "irl/platform/output.hpp"

namespace {

namespace semihosting = irl::platform::semihosting;

constexpr std::uint64_t kMonotonicSpanNs = 20'000'000;  // 20 SysTick periods
constexpr std::uint64_t kSpinNs = 500'000'000;
// QEMU's SysTick runs on virtual time, which follows the host's real time without -icount;
// the bounds are loose so that a busy host does not fail the test, yet a clock off by the
// ratio of the two SysTick sources (25 MHz against 1 MHz) is far outside them.
constexpr std::uint64_t kMinHostNs = 450'000'000;
constexpr std::uint64_t kMaxHostNs = 3'000'000'000;

using Line = irl::TextBuffer<160>;

void Emit(Line& line) {
  line.Append('\n');
  irl::platform::WriteText(line.c_str());
}

int Fail(const char* reason) {
  Line line;
  line.Append("clock: FAILED: ").Append(reason);
  Emit(line);
  return 1;
}

}  // namespace

int main() {
  // Monotonic over many consecutive readings spanning several periods.
  std::uint64_t previous = irl::platform::NowNanoseconds();
  const std::uint64_t first = previous;
  std::uint64_t readings = 0;
  std::uint64_t backwards = 0;
  while (previous - first < kMonotonicSpanNs) {
    const std::uint64_t now = irl::platform::NowNanoseconds();
    if (now < previous) ++backwards;
    previous = now;
    ++readings;
  }
  Line monotonic;
  monotonic.Append("clock: ").AppendUnsigned(readings).Append(" readings over ");
  monotonic.AppendUnsigned(kMonotonicSpanNs / 1'000'000).Append(" ms, ");
  monotonic.AppendUnsigned(backwards).Append(" went backwards");
  Emit(monotonic);
  if (backwards != 0) return Fail("the clock went backwards");

  // Against the host's clock.
  const std::uint32_t frequency = semihosting::TickFrequency();
  std::uint64_t host_start = 0;
  if (frequency == 0 || !semihosting::ElapsedTicks(&host_start)) {
    return Fail("the host does not support SYS_ELAPSED and SYS_TICKFREQ");
  }
  irl::platform::detail::PresetCycleCounter(0xFFFF'FFFFu - 1'000'000u);
  const std::uint64_t start = irl::platform::NowNanoseconds();
  const std::uint64_t cycles_start = irl::platform::NowCycles();
  std::uint64_t cycles_previous = cycles_start;
  std::uint64_t cycles_backwards = 0;
  while (irl::platform::NowNanoseconds() - start < kSpinNs) {
    const std::uint64_t cycles = irl::platform::NowCycles();
    if (cycles < cycles_previous) ++cycles_backwards;
    cycles_previous = cycles;
  }
  const std::uint64_t cycles_spent = irl::platform::NowCycles() - cycles_start;
  std::uint64_t host_end = 0;
  if (!semihosting::ElapsedTicks(&host_end)) return Fail("SYS_ELAPSED failed");
  const std::uint64_t host_ns = (host_end - host_start) * 1'000'000'000u / frequency;
  Line compare;
  compare.Append("clock: ").AppendUnsigned(kSpinNs / 1'000'000).Append(" ms by SysTick took ");
  compare.AppendUnsigned(host_ns / 1'000'000).Append(" ms by the host (tick frequency ");
  compare.AppendUnsigned(frequency).Append(" Hz)");
  Emit(compare);
  if (host_ns < kMinHostNs || host_ns > kMaxHostNs) {
    return Fail("the SysTick clock disagrees with the host's clock");
  }
  Line cycles;
  if (!irl::platform::HasCycleCounter()) {
    cycles.Append("clock: no cycle counter (NowCycles reads ").AppendUnsigned(cycles_spent).Append(')');
    Emit(cycles);
    if (cycles_spent != 0) return Fail("an absent cycle counter counted");
  } else {
    constexpr std::uint64_t kExpected = kSpinNs / 1'000'000 * (irl::platform::mps2_an500::kCoreClockHz / 1000);
    cycles.Append("clock: ").AppendUnsigned(cycles_spent).Append(" cycles in those 500 ms (");
    cycles.AppendUnsigned(kExpected).Append(" expected), ").AppendUnsigned(cycles_backwards).Append(" went backwards");
    Emit(cycles);
    if (cycles_backwards != 0) return Fail("the cycle counter went backwards");
    if (cycles_spent < kExpected * 9 / 10 || cycles_spent > kExpected * 11 / 10) {
      return Fail("the cycle counter disagrees with the SysTick clock");
    }
  }
  Line ok;
  ok.Append("clock: ok");
  Emit(ok);
  return 0;
}
