#include "irl/platform/clock.hpp"

#include <cstdint>

#include "cortex_m7.hpp"
#include "irl/platform/baremetal/mps2_an500.hpp"

namespace irl::platform {

namespace {

using cortex_m7::Register;

constexpr std::uint32_t kTicksPerPeriod = mps2_an500::kCoreClockHz / mps2_an500::kSysTickHz;
constexpr std::uint64_t kNanosecondsPerPeriod = 1'000'000'000u / mps2_an500::kSysTickHz;
static_assert(mps2_an500::kCoreClockHz % mps2_an500::kSysTickHz == 0,
              "the SysTick period must be a whole number of core clock ticks");
static_assert(kTicksPerPeriod - 1 <= cortex_m7::kSysTickMaxReload,
              "the SysTick period must fit the 24-bit reload register");
static_assert(1'000'000'000u % mps2_an500::kCoreClockHz == 0,
              "a core clock tick must be a whole number of nanoseconds");
constexpr std::uint64_t kNanosecondsPerTick = 1'000'000'000u / mps2_an500::kCoreClockHz;

// SysTick periods since StartMonotonicClock(); written only by the SysTick handler.
volatile std::uint64_t g_periods = 0;

// The cycle counter: whether it runs, its wraps counted (in units of 2^32) and its value at
// the last SysTick, both written only by the SysTick handler with interrupts off elsewhere.
bool g_cycle_counter = false;
volatile std::uint64_t g_cycle_wraps = 0;
volatile std::uint32_t g_cycles_at_tick = 0;

/// Powers the DWT, unlocks it and starts CYCCNT from 0; true if the counter is there and runs.
bool StartCycleCounter() {
  Register(cortex_m7::kDemcr) = Register(cortex_m7::kDemcr) | cortex_m7::kDemcrTraceEnable;
  Register(cortex_m7::kDwtLar) = cortex_m7::kDwtUnlock;
  if ((Register(cortex_m7::kDwtCtrl) & cortex_m7::kDwtCtrlNoCycleCounter) != 0) return false;
  Register(cortex_m7::kDwtCyccnt) = 0;
  Register(cortex_m7::kDwtCtrl) = Register(cortex_m7::kDwtCtrl) | cortex_m7::kDwtCtrlCycleCounterEnable;
  if ((Register(cortex_m7::kDwtCtrl) & cortex_m7::kDwtCtrlCycleCounterEnable) == 0) return false;
  // A counter that reads 0 after a few hundred instructions does not count (a model's
  // read-as-zero register).
  for (int spin = 0; spin < 100 && Register(cortex_m7::kDwtCyccnt) == 0; ++spin) {
  }
  return Register(cortex_m7::kDwtCyccnt) != 0;
}

std::uint64_t ReadClock(const void* /*context*/) { return NowNanoseconds(); }

}  // namespace

namespace detail {

void StartMonotonicClock() {
  Register(cortex_m7::kSysTickCsr) = 0;
  Register(cortex_m7::kSysTickRvr) = kTicksPerPeriod - 1;
  Register(cortex_m7::kSysTickCvr) = 0;  // any write clears the counter
  Register(cortex_m7::kSysTickCsr) = cortex_m7::kSysTickProcessorClock | cortex_m7::kSysTickEnable;
  // A cleared counter reads 0 until it reloads on the next tick; a reading then would look
  // like the end of a period. Wait for the reload (bounded, in case the timer does not run),
  // then start counting periods from a clean state.
  for (int spin = 0; spin < 1'000'000 && Register(cortex_m7::kSysTickCvr) == 0; ++spin) {
  }
  g_cycle_counter = StartCycleCounter();
  const std::uint32_t primask = cortex_m7::DisableInterrupts();
  g_periods = 0;
  g_cycle_wraps = 0;
  g_cycles_at_tick = g_cycle_counter ? Register(cortex_m7::kDwtCyccnt) : 0;
  Register(cortex_m7::kIcsr) = cortex_m7::kIcsrPendStClear;
  Register(cortex_m7::kSysTickCsr) =
      cortex_m7::kSysTickProcessorClock | cortex_m7::kSysTickInterrupt | cortex_m7::kSysTickEnable;
  cortex_m7::RestoreInterrupts(primask);
}

extern "C" void IrlSysTickHandler() {
  g_periods = g_periods + 1;
  if (g_cycle_counter) {
    // Masked, so that an exception of higher priority reading NowCycles() never sees the wrap
    // counted but the reading it was counted from not yet stored.
    const std::uint32_t primask = cortex_m7::DisableInterrupts();
    const std::uint32_t now = Register(cortex_m7::kDwtCyccnt);
    if (now < g_cycles_at_tick) g_cycle_wraps = g_cycle_wraps + 1;
    g_cycles_at_tick = now;
    cortex_m7::RestoreInterrupts(primask);
  }
}

void PresetCycleCounter(std::uint32_t value) {
  if (!g_cycle_counter) return;
  const std::uint32_t primask = cortex_m7::DisableInterrupts();
  Register(cortex_m7::kDwtCyccnt) = value;
  g_cycles_at_tick = value;
  cortex_m7::RestoreInterrupts(primask);
}

}  // namespace detail

std::uint64_t NowNanoseconds() {
  // The period count and the down-counter must come from the same period. With interrupts
  // masked the count cannot change under us; a wrap of the counter while masked shows as a
  // pending SysTick, and the counter is then read again after that wrap. Masking interrupts
  // for longer than one period (1 ms) loses periods.
  const std::uint32_t primask = cortex_m7::DisableInterrupts();
  std::uint64_t periods = g_periods;
  std::uint32_t counter = Register(cortex_m7::kSysTickCvr);
  if ((Register(cortex_m7::kIcsr) & cortex_m7::kIcsrPendStSet) != 0) {
    periods += 1;
    counter = Register(cortex_m7::kSysTickCvr);
  }
  cortex_m7::RestoreInterrupts(primask);
  // The counter runs down from kTicksPerPeriod - 1 to 0.
  const std::uint32_t ticks = (kTicksPerPeriod - 1) - (counter & cortex_m7::kSysTickMaxReload);
  return periods * kNanosecondsPerPeriod + static_cast<std::uint64_t>(ticks) * kNanosecondsPerTick;
}

Clock MonotonicClock() { return Clock{&ReadClock, nullptr}; }

bool HasCycleCounter() { return g_cycle_counter; }

std::uint64_t NowCycles() {
  if (!g_cycle_counter) return 0;
  // As NowNanoseconds: a wrap since the last SysTick shows as a reading below the last one.
  const std::uint32_t primask = cortex_m7::DisableInterrupts();
  std::uint64_t wraps = g_cycle_wraps;
  const std::uint32_t now = Register(cortex_m7::kDwtCyccnt);
  if (now < g_cycles_at_tick) wraps += 1;
  cortex_m7::RestoreInterrupts(primask);
  return (wraps << 32) | now;
}

}  // namespace irl::platform
