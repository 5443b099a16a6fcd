# ctest script: a Cortex-M7 image within its memory budget.
#   cmake -DSIZE=arm-none-eabi-size -DELF=image.elf -DREPORT=<its output under QEMU>
#         -DRAM_BUDGET=<bytes> -DFLASH_BUDGET=<bytes> -P check_footprint.cmake
# Flash: what the image stores (code, read-only data, unwind and constructor tables, the initial
# values of .data). RAM: .data + .bss + the stack's high-water mark, which the program measures
# by painting the free RAM and reports as "stack_bytes" (the .stack section only reserves a
# minimum for the linker's check and is not counted).
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND "${SIZE}" -A -d "${ELF}" OUTPUT_VARIABLE table RESULT_VARIABLE result)
if(NOT result STREQUAL "0")
  message(FATAL_ERROR "${SIZE} ${ELF} failed: ${result}")
endif()
# Sections are told apart by where they live, so that one the linker script does not name is
# counted too: at 0x20000000 and above (DATA), RAM, and flash as well for .data, whose initial
# values are stored after the code; below it, flash, unless it is not loaded at all (debug
# information, comments, attributes, all at address 0). The .stack section only reserves room.
set(flash 0)
set(data 0)
set(bss 0)
string(REPLACE "\n" ";" rows "${table}")
foreach(row IN LISTS rows)
  if(row MATCHES "^(\\.[A-Za-z0-9_.]+) +([0-9]+) +([0-9]+)")
    set(section "${CMAKE_MATCH_1}")
    set(bytes "${CMAKE_MATCH_2}")
    set(address "${CMAKE_MATCH_3}")
    if(address GREATER_EQUAL 536870912)  # 0x20000000
      if(section STREQUAL ".stack")
        continue()
      elseif(section STREQUAL ".data")
        math(EXPR flash "${flash} + ${bytes}")
        set(data ${bytes})
      else()
        math(EXPR bss "${bss} + ${bytes}")
      endif()
    elseif(NOT section MATCHES "^\\.(debug_|comment$|ARM\\.attributes$)")
      math(EXPR flash "${flash} + ${bytes}")
    endif()
  endif()
endforeach()
if(flash EQUAL 0)
  message(FATAL_ERROR "no code sections in the table of ${ELF}:\n${table}")
endif()
if(NOT EXISTS "${REPORT}")
  message(FATAL_ERROR "${REPORT} does not exist: the image's run under QEMU (its comparison test) writes it")
endif()
file(READ "${REPORT}" report)
if(NOT report MATCHES "\"stack_bytes\": ([0-9]+)")
  message(FATAL_ERROR "${REPORT} has no \"stack_bytes\": the run did not finish or does not measure its stack")
endif()
set(stack ${CMAKE_MATCH_1})
math(EXPR ram "${data} + ${bss} + ${stack}")
math(EXPR ram_kib "(${ram} + 1023) / 1024")
math(EXPR flash_kib "(${flash} + 1023) / 1024")
math(EXPR ram_budget_kib "${RAM_BUDGET} / 1024")
math(EXPR flash_budget_kib "${FLASH_BUDGET} / 1024")
message("${ELF}:\n  flash ${flash} bytes (${flash_kib} KiB) of ${flash_budget_kib} KiB\n"
        "  RAM ${ram} bytes (${ram_kib} KiB) of ${ram_budget_kib} KiB: .data ${data} + .bss and other RAM sections ${bss} + stack ${stack}")
if(ram GREATER RAM_BUDGET OR flash GREATER FLASH_BUDGET)
  message(FATAL_ERROR "over budget: ${ELF}")
endif()
