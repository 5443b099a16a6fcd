# GoogleTest suites, run by ctest. GoogleTest is built from Debian's source package so that the
# same suites cross-compile for aarch64 and run there under qemu.
if(NOT TARGET GTest::gtest_main)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(IRL_GTEST_SOURCE "/usr/src/googletest" CACHE PATH "GoogleTest sources")
  add_subdirectory(${IRL_GTEST_SOURCE} ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL SYSTEM)
endif()
include(GoogleTest)

# irl_add_test(NAME name SOURCES ... LIBS ...): one GoogleTest binary, its tests listed in ctest.
function(irl_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_options(${ARG_NAME} PRIVATE ${IRL_WARNINGS} -Werror)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${ARG_NAME}")
endfunction()

add_subdirectory(core)
add_subdirectory(domains)
add_subdirectory(learning)
add_subdirectory(dynamics)
add_subdirectory(stress)
if(IRL_TARGET STREQUAL "host")
  add_subdirectory(host)
  add_subdirectory(platform)
  add_subdirectory(firmware)
  add_subdirectory(install)
  add_subdirectory(docs)
  add_subdirectory(reproduction)
  add_subdirectory(fuzz)
endif()
