# Two programs, each one source for every target:
#  - the smoke program (smoke.cpp): each core algorithm on a seeded random MDP, results as bits;
#    irl_smoke_host on the host, irl_smoke.elf on the Cortex-M7 (semihosting under QEMU);
#  - the patrol observer (patrol_onboard.cpp): learns two patrollers from a canned observation
#    log with mIRL*+Int, predicts them, plans a way past and learns their transition function;
#    irl_patrol_onboard on the host and on aarch64 Linux, irl_patrol_onboard.elf on the Cortex-M7.
# tests/firmware runs them on each target and compares the outputs byte for byte.
set(IRL_SMOKE_SOURCES main.cpp smoke.cpp)
set(IRL_PATROL_SOURCES patrol_main.cpp patrol_onboard.cpp)

if(IRL_TARGET STREQUAL "baremetal")
  find_program(IRL_ARM_SIZE NAMES arm-none-eabi-size REQUIRED)
  foreach(program irl_smoke irl_patrol_onboard)
    if(program STREQUAL "irl_smoke")
      add_executable(${program} ${IRL_SMOKE_SOURCES})
    else()
      add_executable(${program} ${IRL_PATROL_SOURCES})
      target_compile_definitions(${program} PRIVATE IRL_FIRMWARE_TARGET="cortex-m7" IRL_FIRMWARE_PAINT_STACK=1)
    endif()
    target_link_libraries(${program} PRIVATE irl_core irl_domains irl_platform)
    target_compile_options(${program} PRIVATE ${IRL_STRICT_WARNINGS})
    set_target_properties(${program} PROPERTIES SUFFIX ".elf")
    target_link_options(${program} PRIVATE "LINKER:-Map=$<TARGET_FILE_DIR:${program}>/${program}.map")
    # Show the image size after every link.
    add_custom_command(TARGET ${program} POST_BUILD COMMAND ${IRL_ARM_SIZE} $<TARGET_FILE:${program}> VERBATIM)
  endforeach()
else()
  if(IRL_TARGET STREQUAL "host")
    set(smoke_name irl_smoke_host)
  else()
    set(smoke_name irl_smoke)
  endif()
  add_executable(${smoke_name} ${IRL_SMOKE_SOURCES})
  target_link_libraries(${smoke_name} PRIVATE irl_core irl_domains irl_platform)
  target_compile_options(${smoke_name} PRIVATE ${IRL_STRICT_WARNINGS})

  add_executable(irl_patrol_onboard ${IRL_PATROL_SOURCES})
  target_link_libraries(irl_patrol_onboard PRIVATE irl_core irl_domains irl_platform)
  target_compile_options(irl_patrol_onboard PRIVATE ${IRL_STRICT_WARNINGS})
  if(IRL_TARGET STREQUAL "linux-cross")
    target_compile_definitions(irl_patrol_onboard PRIVATE IRL_FIRMWARE_TARGET="${CMAKE_SYSTEM_PROCESSOR}-linux")
  else()
    target_compile_definitions(irl_patrol_onboard PRIVATE IRL_FIRMWARE_TARGET="host")
  endif()
endif()
