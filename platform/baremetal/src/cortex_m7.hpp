#pragma once
// Internal to platform/baremetal: the Armv7-M system registers the start-up code and the clock
// touch (addresses from the Armv7-M Architecture Reference Manual, System Control Space).

#include <cstdint>

namespace irl::platform::cortex_m7 {

/// A memory-mapped 32-bit register.
inline volatile std::uint32_t& Register(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// System Control Block.
inline constexpr std::uintptr_t kIcsr = 0xE000'ED04;   ///< Interrupt Control and State
inline constexpr std::uintptr_t kVtor = 0xE000'ED08;   ///< Vector Table Offset
inline constexpr std::uintptr_t kCcr = 0xE000'ED14;    ///< Configuration and Control
inline constexpr std::uintptr_t kShcsr = 0xE000'ED24;  ///< System Handler Control and State
inline constexpr std::uintptr_t kCfsr = 0xE000'ED28;   ///< Configurable Fault Status
inline constexpr std::uintptr_t kHfsr = 0xE000'ED2C;   ///< HardFault Status
inline constexpr std::uintptr_t kMmfar = 0xE000'ED34;  ///< MemManage Fault Address
inline constexpr std::uintptr_t kBfar = 0xE000'ED38;   ///< BusFault Address
inline constexpr std::uintptr_t kCpacr = 0xE000'ED88;  ///< Coprocessor Access Control

inline constexpr std::uint32_t kIcsrPendStSet = 1u << 26;       ///< SysTick exception pending
inline constexpr std::uint32_t kIcsrPendStClear = 1u << 25;     ///< clears a pending SysTick
inline constexpr std::uint32_t kCcrDivideByZeroTrap = 1u << 4;  ///< DIV_0_TRP
inline constexpr std::uint32_t kShcsrMemFaultEnable = 1u << 16;
inline constexpr std::uint32_t kShcsrBusFaultEnable = 1u << 17;
inline constexpr std::uint32_t kShcsrUsageFaultEnable = 1u << 18;
inline constexpr std::uint32_t kCfsrMemManageValidAddress = 1u << 7;  ///< MMARVALID
inline constexpr std::uintptr_t kDemcr = 0xE000'EDFC;  ///< Debug Exception and Monitor Control
inline constexpr std::uint32_t kDemcrTraceEnable = 1u << 24;  ///< TRCENA: powers the DWT

// Data Watchpoint and Trace unit: the cycle counter.
inline constexpr std::uintptr_t kDwtCtrl = 0xE000'1000;    ///< Control
inline constexpr std::uintptr_t kDwtCyccnt = 0xE000'1004;  ///< Cycle Count
inline constexpr std::uintptr_t kDwtLar = 0xE000'1FB0;     ///< Lock Access (Cortex-M7)
inline constexpr std::uint32_t kDwtUnlock = 0xC5AC'CE55;
inline constexpr std::uint32_t kDwtCtrlCycleCounterEnable = 1u << 0;  ///< CYCCNTENA
inline constexpr std::uint32_t kDwtCtrlNoCycleCounter = 1u << 25;     ///< NOCYCCNT
inline constexpr std::uint32_t kCfsrBusFaultValidAddress = 1u << 15;  ///< BFARVALID

// SysTick timer.
inline constexpr std::uintptr_t kSysTickCsr = 0xE000'E010;  ///< Control and Status
inline constexpr std::uintptr_t kSysTickRvr = 0xE000'E014;  ///< Reload Value
inline constexpr std::uintptr_t kSysTickCvr = 0xE000'E018;  ///< Current Value

inline constexpr std::uint32_t kSysTickEnable = 1u << 0;
inline constexpr std::uint32_t kSysTickInterrupt = 1u << 1;
inline constexpr std::uint32_t kSysTickProcessorClock = 1u << 2;  ///< CLKSOURCE
inline constexpr std::uint32_t kSysTickMaxReload = 0x00FF'FFFF;   ///< the counter has 24 bits

/// Exception numbers (IPSR) of the system exceptions.
inline constexpr std::uint32_t kExceptionNmi = 2;
inline constexpr std::uint32_t kExceptionHardFault = 3;
inline constexpr std::uint32_t kExceptionMemManage = 4;
inline constexpr std::uint32_t kExceptionBusFault = 5;
inline constexpr std::uint32_t kExceptionUsageFault = 6;
inline constexpr std::uint32_t kExceptionSvCall = 11;
inline constexpr std::uint32_t kExceptionDebugMonitor = 12;
inline constexpr std::uint32_t kExceptionPendSv = 14;
inline constexpr std::uint32_t kExceptionSysTick = 15;
inline constexpr std::uint32_t kFirstExternalInterrupt = 16;

/// Masks interrupts and returns the previous PRIMASK, for RestoreInterrupts.
inline std::uint32_t DisableInterrupts() {
  std::uint32_t primask = 0;
  asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask) : : "memory");
  return primask;
}

/// Restores PRIMASK as DisableInterrupts found it.
inline void RestoreInterrupts(std::uint32_t primask) {
  asm volatile("msr primask, %0" : : "r"(primask) : "memory");
}

}  // namespace irl::platform::cortex_m7

namespace irl::platform::detail {

/// Starts the SysTick at kSysTickHz with its interrupt; called once by the start-up code.
void StartMonotonicClock();

/// The SysTick exception handler: counts elapsed periods.
extern "C" void IrlSysTickHandler();

}  // namespace irl::platform::detail
