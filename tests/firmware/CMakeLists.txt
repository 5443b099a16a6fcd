# Firmware tests, run by ctest.
#
# Bare metal (cortex-m7 preset): the smoke image and the patrol observer run under
# qemu-system-arm (mps2-an500) and must print exactly what their host builds print (the patrol
# observer's "target" line aside); the patrol observer must fit its RAM and flash budget; the
# images must hold no heap and no exception support; and three small images check the clock,
# the fault handlers and the exit status. aarch64 (aarch64 preset): both programs under
# qemu-aarch64 against their host builds. Host: the smoke program ends with "smoke: ok", the patrol
# observer decides what `irl patrol` decides, and its embedded log is what `irl patrol` observes.
set(IRL_FIRMWARE_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}")
set(IRL_FIRMWARE_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/output")

if(IRL_TARGET STREQUAL "baremetal")
  set(IRL_HOST_SMOKE_EXE "" CACHE FILEPATH
      "irl_smoke_host built on the host, whose output the QEMU run must match")
  set(IRL_HOST_PATROL_EXE "" CACHE FILEPATH
      "irl_patrol_onboard built on the host, whose output the QEMU run must match")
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

  # The patrol observer, counting instructions (-icount shift=0: its clock then reads one
  # nanosecond per instruction); its output is kept for the footprint check.
  add_test(NAME firmware.patrol_onboard_under_qemu_matches_host
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${IRL_QEMU_SYSTEM_ARM}
      -DELF=$<TARGET_FILE:irl_patrol_onboard>
      -DICOUNT=ON
      -DHOST_EXE=${IRL_HOST_PATROL_EXE}
      -DHOST_TARGET=irl_patrol_onboard
      -DNAME=patrol_onboard
      -DDROP_MEMBER=target
      -DTIMEOUT=1200
      "-DSOURCES=${PROJECT_SOURCE_DIR}/firmware_demo/patrol_onboard.cpp;${PROJECT_SOURCE_DIR}/firmware_demo/patrol_log.inc"
      -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
      -P ${IRL_FIRMWARE_SCRIPTS}/compare_with_host.cmake)
  set_tests_properties(firmware.patrol_onboard_under_qemu_matches_host PROPERTIES TIMEOUT 1300
                       FIXTURES_SETUP patrol_onboard_run)
  # The budget of the 124-state, two-patroller observer: 256 KiB of RAM and of flash.
  add_test(NAME firmware.patrol_onboard_fits_256_kib_of_ram_and_flash
    COMMAND ${CMAKE_COMMAND} -DSIZE=${IRL_ARM_SIZE} -DELF=$<TARGET_FILE:irl_patrol_onboard>
            -DREPORT=${IRL_FIRMWARE_OUTPUT}/patrol_onboard_target.txt -DRAM_BUDGET=262144 -DFLASH_BUDGET=262144
            -P ${IRL_FIRMWARE_SCRIPTS}/check_footprint.cmake)
  # The check itself: the same image against a 128 KiB RAM budget must fail.
  add_test(NAME firmware.footprint_check_catches_an_image_over_budget
    COMMAND ${CMAKE_COMMAND} -DSIZE=${IRL_ARM_SIZE} -DELF=$<TARGET_FILE:irl_patrol_onboard>
            -DREPORT=${IRL_FIRMWARE_OUTPUT}/patrol_onboard_target.txt -DRAM_BUDGET=131072 -DFLASH_BUDGET=262144
            -P ${IRL_FIRMWARE_SCRIPTS}/check_footprint.cmake)
  set_tests_properties(firmware.patrol_onboard_fits_256_kib_of_ram_and_flash
                       firmware.footprint_check_catches_an_image_over_budget
                       PROPERTIES FIXTURES_REQUIRED patrol_onboard_run)
  set_tests_properties(firmware.footprint_check_catches_an_image_over_budget PROPERTIES
                       PASS_REGULAR_EXPRESSION "over budget:")

  foreach(image irl_smoke irl_patrol_onboard irl_clock_check irl_fault_check irl_exit_status_check)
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
elseif(IRL_TARGET STREQUAL "linux-cross")
  set(IRL_HOST_SMOKE_EXE "" CACHE FILEPATH "irl_smoke_host built on the host, whose output must be matched")
  set(IRL_HOST_PATROL_EXE "" CACHE FILEPATH "irl_patrol_onboard built on the host, whose output must be matched")
  add_test(NAME firmware.smoke_on_aarch64_matches_host
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DEXE=$<TARGET_FILE:irl_smoke>
            -DHOST_EXE=${IRL_HOST_SMOKE_EXE} -DNAME=smoke -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -P ${IRL_FIRMWARE_SCRIPTS}/compare_with_host.cmake)
  add_test(NAME firmware.patrol_onboard_on_aarch64_matches_host
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DEXE=$<TARGET_FILE:irl_patrol_onboard>
            -DHOST_EXE=${IRL_HOST_PATROL_EXE} -DHOST_TARGET=irl_patrol_onboard -DNAME=patrol_onboard
            -DDROP_MEMBER=target -DTIMEOUT=600 -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -P ${IRL_FIRMWARE_SCRIPTS}/compare_with_host.cmake)
  set_tests_properties(firmware.patrol_onboard_on_aarch64_matches_host PROPERTIES TIMEOUT 700)
elseif(IRL_TARGET STREQUAL "host")
  add_test(NAME firmware.smoke_host_ends_ok
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:irl_smoke_host> -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -P ${IRL_FIRMWARE_SCRIPTS}/check_host_smoke.cmake)
  add_test(NAME firmware.patrol_onboard_is_the_observer_of_irl_patrol
    COMMAND /usr/bin/python3 ${IRL_FIRMWARE_SCRIPTS}/patrol_onboard_is_irl_patrol.py $<TARGET_FILE:irl>
            $<TARGET_FILE:irl_patrol_onboard>)
  add_test(NAME firmware.patrol_log_is_what_irl_patrol_observes
    COMMAND ${CMAKE_COMMAND} -DIRL=$<TARGET_FILE:irl> -DOUTPUT_DIR=${IRL_FIRMWARE_OUTPUT}
            -DEXPECTED=${PROJECT_SOURCE_DIR}/firmware_demo/patrol_log.inc
            -DSCRIPT=${PROJECT_SOURCE_DIR}/firmware_demo/make_patrol_log.cmake
            -P ${IRL_FIRMWARE_SCRIPTS}/check_patrol_log.cmake)
endif()
