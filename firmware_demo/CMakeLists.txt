# The smoke program: one source, built for the host (irl_smoke_host, standard output) and for
# the Cortex-M7 (irl_smoke.elf, semihosting under QEMU). tests/firmware compares the two
# outputs byte for byte.
set(IRL_SMOKE_SOURCES main.cpp smoke.cpp)

if(IRL_TARGET STREQUAL "baremetal")
  add_executable(irl_smoke ${IRL_SMOKE_SOURCES})
  target_link_libraries(irl_smoke PRIVATE irl_core irl_domains irl_platform)
  target_compile_options(irl_smoke PRIVATE ${IRL_STRICT_WARNINGS})
  set_target_properties(irl_smoke PROPERTIES SUFFIX ".elf")
  target_link_options(irl_smoke PRIVATE "LINKER:-Map=$<TARGET_FILE_DIR:irl_smoke>/irl_smoke.map")

  # Show the image size after every link.
  find_program(IRL_ARM_SIZE NAMES arm-none-eabi-size REQUIRED)
  add_custom_command(TARGET irl_smoke POST_BUILD
    COMMAND ${IRL_ARM_SIZE} $<TARGET_FILE:irl_smoke>
    VERBATIM)
else()
  add_executable(irl_smoke_host ${IRL_SMOKE_SOURCES})
  target_link_libraries(irl_smoke_host PRIVATE irl_core irl_domains irl_platform)
  target_compile_options(irl_smoke_host PRIVATE ${IRL_STRICT_WARNINGS})
endif()
