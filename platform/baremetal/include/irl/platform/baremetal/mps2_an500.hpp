#pragma once
/// \file
/// Facts about the board the Cortex-M7 firmware runs on: the Arm MPS2 with the AN500 FPGA image,
/// as QEMU's `mps2-an500` machine models it (hw/arm/mps2.c). The memory map is repeated in the
/// linker script `platform/baremetal/mps2_an500.ld`.

#include <cstdint>

namespace irl::platform::mps2_an500 {

/// Core clock (SYSCLK) in Hz. QEMU drives the SysTick's processor clock (CLKSOURCE = 1) with it;
/// the SysTick's external reference clock is 1 MHz and is not used.
inline constexpr std::uint32_t kCoreClockHz = 25'000'000;

/// SysTick interrupts per second; each extends the 24-bit down-counter by one period.
inline constexpr std::uint32_t kSysTickHz = 1'000;

/// ZBT SSRAM1: code, read-only data and the vector table (4 MiB at address 0).
inline constexpr std::uintptr_t kCodeBase = 0x0000'0000;
inline constexpr std::uintptr_t kCodeBytes = 4u << 20;

/// ZBT SSRAM2 and 3: data, bss and the main stack (4 MiB).
inline constexpr std::uintptr_t kDataBase = 0x2000'0000;
inline constexpr std::uintptr_t kDataBytes = 4u << 20;

/// External interrupt lines QEMU wires to the NVIC on this board.
inline constexpr int kExternalInterrupts = 32;

}  // namespace irl::platform::mps2_an500

namespace irl::platform::detail {

/// Sets the DWT's 32-bit cycle counter to `value` (nothing when the core has none), keeping
/// NowCycles() consistent from then on: for tests that make the counter wrap within a short
/// measurement. A NowCycles() reading before the call is not comparable with one after it.
void PresetCycleCounter(std::uint32_t value);

}  // namespace irl::platform::detail
