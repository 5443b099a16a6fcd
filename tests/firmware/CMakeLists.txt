# Firmware tests, run by ctest.
#
# Bare metal (cortex-m7 preset): the smoke image runs under qemu-system-arm (mps2-an500) and
# must print exactly what the host build prints; the image must hold no heap and no exception
# support; its size is shown; and three small images check the clock, the fault handlers and
# the exit status. Host: the host smoke program runs and ends with "smoke: ok".
set(IRL_FIRMWARE_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}")
set(IRL_FIRMWARE_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/output")

if(IRL_TARGET STREQUAL "baremetal")
  set(IRL_HOST_SMOKE_EXE "" CACHE FILEPATH
      "irl_smoke_host built on the host, whose output the QEMU run must match")
  find_program(IRL_QEMU_SYSTEM_ARM NAMES qemu-system-arm)
  find_program(IRL_ARM_SIZE NAMES arm-none-eabi-size REQUIRED)
  if(NOT CMAKE_NM)
    find_program(CMAKE_NM NAMES arm-none-eabi-nm REQUIRED)
  endif()

  # irl_add_firmware_check(<name> <source>): a small image built like the smoke program.
  function(irl_add_firmware_check name source)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE irl_core irl_domains irl_platform)
    target_compile_options(${name} PRIVATE ${IRL_STRICT_WARNINGS})
    set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  endfunction()
  irl_add_firmware_check(irl_clock_check clock_check.cpp)
  irl_add_firmware_check(irl_fault_check fault_check.cpp)
  irl_add_firmware_check(irl_exit_status_check exit_status_check.cpp)

  add_test(NAME firmware.smoke_under_qemu_matches_host
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${IRL_QEMU_SYSTEM_ARM}
      -DELF=$<TARGET_FILE:irl_smoke>
      -DHOST_EXE=${IRL_HOST_SMOKE_EXE}
      "-DSOURCES=${PROJECT_SOURCE_DIR}/firmware_demo/smoke.cpp;${PROJECT_SOURCE_DIR}/firmware_demo/main.cpp"
      -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
      -P ${IRL_FIRMWARE_SCRIPTS}/compare_with_host.cmake)
  set_tests_properties(firmware.smoke_under_qemu_matches_host PROPERTIES TIMEOUT 300)

  foreach(image irl_smoke irl_clock_check irl_fault_check irl_exit_status_check)
    add_test(NAME firmware.${image}_has_no_heap_or_exceptions
      COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:${image}>
              -P ${IRL_FIRMWARE_SCRIPTS}/check_symbols.cmake)
  endforeach()

  # The check itself: a canary object referencing each kind of forbidden symbol must be caught.
  add_library(irl_forbidden_canary OBJECT forbidden_canary.cpp)
  target_compile_options(irl_forbidden_canary PRIVATE -O0)
  add_test(NAME firmware.symbol_check_catches_forbidden
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DELF=$<TARGET_OBJECTS:irl_forbidden_canary>"
            "-DEXPECT=malloc;calloc;realloc;free;_Znwj;_Znaj;_ZnwjRKSt9nothrow_t;_ZnwjSt11align_val_t;_ZdlPv;_ZdaPv;_ZdlPvj;_ZdlPvSt11align_val_t;__cxa_allocate_exception;__cxa_throw;__cxa_begin_catch;__cxa_end_catch;__cxa_atexit;__gxx_personality_v0;_Unwind_Resume;_sbrk;printf;snprintf;fprintf"
            -P ${IRL_FIRMWARE_SCRIPTS}/check_symbols.cmake)

  add_test(NAME firmware.smoke_image_size
    COMMAND ${IRL_ARM_SIZE} -B -d $<TARGET_FILE:irl_smoke>)

  add_test(NAME firmware.clock_follows_host_time
    COMMAND ${CMAKE_COMMAND} -DQEMU=${IRL_QEMU_SYSTEM_ARM} -DELF=$<TARGET_FILE:irl_clock_check>
            -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT} -DEXPECT_STATUS=0 "-DEXPECT_OUTPUT=clock: ok"
            -P ${IRL_FIRMWARE_SCRIPTS}/run_firmware.cmake)
  add_test(NAME firmware.fault_is_reported_and_fails
    COMMAND ${CMAKE_COMMAND} -DQEMU=${IRL_QEMU_SYSTEM_ARM} -DELF=$<TARGET_FILE:irl_fault_check>
            -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT} -DEXPECT_STATUS=134
            "-DEXPECT_OUTPUT=fault: UsageFault \\(exception 6\\) pc=0x[0-9a-f]+ .*cfsr=0x00010000"
            -P ${IRL_FIRMWARE_SCRIPTS}/run_firmware.cmake)
  add_test(NAME firmware.exit_status_reaches_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${IRL_QEMU_SYSTEM_ARM}
            -DELF=$<TARGET_FILE:irl_exit_status_check> -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -DEXPECT_STATUS=7 -P ${IRL_FIRMWARE_SCRIPTS}/run_firmware.cmake)
  set_tests_properties(firmware.clock_follows_host_time firmware.fault_is_reported_and_fails
                       firmware.exit_status_reaches_qemu PROPERTIES TIMEOUT 120)
elseif(IRL_TARGET STREQUAL "host")
  add_test(NAME firmware.smoke_host_ends_ok
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:irl_smoke_host> -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -P ${IRL_FIRMWARE_SCRIPTS}/check_host_smoke.cmake)
endif()
