# ctest script: the observation log the patrol observer embeds is what `irl patrol` observes now.
#   cmake -DIRL=irl -DSCRIPT=firmware_demo/make_patrol_log.cmake -DEXPECTED=firmware_demo/patrol_log.inc
#         -DOUTPUT_DIR=... -P check_patrol_log.cmake
cmake_minimum_required(VERSION 3.25)
file(MAKE_DIRECTORY "${OUTPUT_DIR}")
set(fresh "${OUTPUT_DIR}/patrol_log.inc")
execute_process(COMMAND "${CMAKE_COMMAND}" -DIRL=${IRL} -DOUT=${fresh} -P "${SCRIPT}" RESULT_VARIABLE result)
if(NOT result STREQUAL "0")
  message(FATAL_ERROR "${SCRIPT} failed: ${result}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${EXPECTED}" "${fresh}" RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "${EXPECTED} is not what irl patrol observes now (${fresh}); if the change to the patrol is "
                      "meant, regenerate it:\n  cmake -DIRL=build/host-release/tools/irl -DOUT=${EXPECTED} -P ${SCRIPT}")
endif()
message("${EXPECTED} is what irl patrol observes")
