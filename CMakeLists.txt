cmake_minimum_required(VERSION 3.25)
# The version is written once, in core/include/irl/version.hpp.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/core/include/irl/version.hpp" irl_version_line
     REGEX "kVersion\\[\\] = \"[0-9]+\\.[0-9]+\\.[0-9]+\";")
if(NOT irl_version_line MATCHES "\"([0-9]+\\.[0-9]+\\.[0-9]+)\"")
  message(FATAL_ERROR "core/include/irl/version.hpp: no kVersion = \"major.minor.patch\" line")
endif()
project(irl VERSION ${CMAKE_MATCH_1} DESCRIPTION "Onboard inverse reinforcement learning" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# IRL_TARGET selects what is built: "host" (everything), "linux-cross" (core, platform and the
# core's tests, run under an emulator) or "baremetal" (core, platform and firmware images).
set(IRL_TARGET "host" CACHE STRING "host, linux-cross or baremetal")
set_property(CACHE IRL_TARGET PROPERTY STRINGS host linux-cross baremetal)
option(IRL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IRL_BUILD_BENCHMARKS "Build the Google Benchmark suites (host only)" ON)
option(IRL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IRL_FUZZ "Build only the libFuzzer targets of the file readers, tests/fuzz (clang, host)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(IrlWarnings)

if(IRL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# IRL_FUZZ: every library is compiled with libFuzzer's coverage instrumentation (fuzzer-no-link)
# and the sanitizers, so that the fuzzer sees and checks the readers in irl::host; the binaries
# in tests/fuzz add libFuzzer itself at link time. Nothing else is built.
if(IRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT IRL_TARGET STREQUAL "host")
    message(FATAL_ERROR "IRL_FUZZ needs clang and IRL_TARGET host (use the fuzz preset)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(domains)
add_subdirectory(platform)

if(IRL_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(IRL_TARGET STREQUAL "baremetal")
  add_subdirectory(firmware_demo)
  if(IRL_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests/firmware)
  endif()
else()
  if(IRL_TARGET STREQUAL "host")
    add_subdirectory(tools)
    add_subdirectory(sim_bullet)
  endif()
  add_subdirectory(firmware_demo)
  if(IRL_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  if(IRL_TARGET STREQUAL "host" AND IRL_BUILD_BENCHMARKS)
    add_subdirectory(bench)
  endif()
endif()

include(IrlInstall)
