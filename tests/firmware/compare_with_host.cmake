# ctest script: a firmware program on a target must print byte for byte what its host build
# prints, but for the line of the JSON member DROP_MEMBER when one is named (the target's own
# name and counts).
#   Cortex-M7:  cmake -DQEMU=qemu-system-arm -DELF=image.elf [-DICOUNT=ON] ...
#   aarch64:    cmake "-DEMULATOR=qemu-aarch64;-L;/usr/aarch64-linux-gnu" -DEXE=program ...
#   both:       -DHOST_EXE=<host build> -DNAME=<output prefix> -DOUTPUT_DIR=... [-DDROP_MEMBER=<name>]
#               [-DSOURCES=a.cpp;b.cpp] [-DHOST_TARGET=<host target name, for the hint>]
#               [-DTIMEOUT=<s>] -P compare_with_host.cmake
# The target's full output is kept in OUTPUT_DIR/<NAME>_target.txt for later checks.
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/qemu.cmake")

if(NOT NAME)
  set(NAME smoke)
endif()
if(NOT HOST_TARGET)
  set(HOST_TARGET irl_smoke_host)
endif()
if(NOT TIMEOUT)
  set(TIMEOUT 120)
endif()
set(build_hint "cmake --preset host-release && cmake --build --preset host-release --target ${HOST_TARGET}")
if(NOT HOST_EXE)
  message(FATAL_ERROR "The host build of the program is not given. Build it with\n  ${build_hint}\n"
                      "and configure this build with its path (the cortex-m7 and aarch64 presets set "
                      "IRL_HOST_SMOKE_EXE and IRL_HOST_PATROL_EXE to the host-release build).")
endif()
if(NOT EXISTS "${HOST_EXE}")
  message(FATAL_ERROR "The host program ${HOST_EXE} does not exist. Build it with\n  ${build_hint}")
endif()
foreach(source IN LISTS SOURCES)
  if("${source}" IS_NEWER_THAN "${HOST_EXE}")
    message(WARNING "${source} is newer than ${HOST_EXE}; if the outputs differ, rebuild it with\n  ${build_hint}")
  endif()
endforeach()

file(MAKE_DIRECTORY "${OUTPUT_DIR}")
set(host_out "${OUTPUT_DIR}/${NAME}_host.txt")
set(host_err "${OUTPUT_DIR}/${NAME}_host.stderr.txt")
set(target_out "${OUTPUT_DIR}/${NAME}_target.txt")
set(target_err "${OUTPUT_DIR}/${NAME}_target.stderr.txt")

execute_process(COMMAND "${HOST_EXE}" INPUT_FILE /dev/null OUTPUT_FILE "${host_out}"
                ERROR_FILE "${host_err}" RESULT_VARIABLE host_result TIMEOUT ${TIMEOUT})
if(NOT host_result STREQUAL "0")
  irl_print_file("host output" "${host_out}")
  irl_print_file("host stderr" "${host_err}")
  message(FATAL_ERROR "${HOST_EXE} failed: ${host_result}")
endif()

if(ELF)
  set(shown "${ELF}")
  if(ICOUNT)
    irl_run_qemu(QEMU "${QEMU}" ELF "${ELF}" STDOUT "${target_out}" STDERR "${target_err}" RESULT target_result
                 TIMEOUT ${TIMEOUT} ICOUNT)
  else()
    irl_run_qemu(QEMU "${QEMU}" ELF "${ELF}" STDOUT "${target_out}" STDERR "${target_err}" RESULT target_result
                 TIMEOUT ${TIMEOUT})
  endif()
else()
  set(shown "${EXE}")
  execute_process(COMMAND ${EMULATOR} "${EXE}" INPUT_FILE /dev/null OUTPUT_FILE "${target_out}"
                  ERROR_FILE "${target_err}" RESULT_VARIABLE target_result TIMEOUT ${TIMEOUT})
endif()
if(NOT target_result STREQUAL "0")
  irl_print_file("target output" "${target_out}")
  irl_print_file("target stderr" "${target_err}")
  message(FATAL_ERROR "running ${shown} failed: ${target_result}")
endif()

# With DROP_MEMBER=<name>, the line of the JSON member "<name>" (the target's own name and
# counts) is taken out of both outputs, and the rest must agree byte for byte: the outputs are
# read as hexadecimal text (file(READ) in text mode would drop carriage returns) and cut at the
# member's line.
function(irl_without_member file member out_var)
  file(READ "${file}" hex HEX)
  string(HEX "\"${member}\": " marker)
  string(FIND "${hex}" "${marker}" at)
  math(EXPR odd "${at} % 2")
  if(at LESS 0 OR odd)
    message(FATAL_ERROR "${file} has no member \"${member}\"")
  endif()
  # Back to the start of its line (after the previous line feed, 0a at a byte boundary) ...
  set(begin ${at})
  while(begin GREATER 0)
    math(EXPR before "${begin} - 2")
    string(SUBSTRING "${hex}" ${before} 2 byte)
    if(byte STREQUAL "0a")
      break()
    endif()
    set(begin ${before})
  endwhile()
  # ... and on to the end of it, its line feed included.
  string(LENGTH "${hex}" length)
  set(end ${at})
  while(end LESS length)
    string(SUBSTRING "${hex}" ${end} 2 byte)
    math(EXPR end "${end} + 2")
    if(byte STREQUAL "0a")
      break()
    endif()
  endwhile()
  string(SUBSTRING "${hex}" 0 ${begin} head)
  string(SUBSTRING "${hex}" ${end} -1 tail)
  set(${out_var} "${head}${tail}" PARENT_SCOPE)
endfunction()
if(DROP_MEMBER)
  irl_without_member("${host_out}" "${DROP_MEMBER}" host_hex)
  irl_without_member("${target_out}" "${DROP_MEMBER}" target_hex)
  if(host_hex STREQUAL target_hex)
    string(LENGTH "${host_hex}" compared)
    math(EXPR compared "${compared} / 2")
    file(STRINGS "${target_out}" own REGEX "\"${DROP_MEMBER}\": ")
    message("${shown} prints what ${HOST_EXE} prints, byte for byte (${compared} bytes compared); "
            "its own line:\n${own}")
    return()
  endif()
endif()
set(host_cmp "${host_out}")
set(target_cmp "${target_out}")

execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${host_cmp}" "${target_cmp}" RESULT_VARIABLE same)
file(SIZE "${host_cmp}" host_bytes)
file(SIZE "${target_cmp}" target_bytes)
if(NOT same EQUAL 0)
  find_program(DIFF diff)
  if(DIFF)
    execute_process(COMMAND "${DIFF}" -u --label host --label target "${host_cmp}" "${target_cmp}"
                    OUTPUT_VARIABLE difference)
  else()
    # No diff program: report the first line that differs.
    file(STRINGS "${host_cmp}" host_lines)
    file(STRINGS "${target_cmp}" target_lines)
    list(LENGTH host_lines host_count)
    list(LENGTH target_lines target_count)
    set(difference "host has ${host_count} lines, target ${target_count}\n")
    set(line 0)
    while(line LESS host_count AND line LESS target_count)
      list(GET host_lines ${line} h)
      list(GET target_lines ${line} q)
      if(NOT h STREQUAL q)
        math(EXPR number "${line} + 1")
        string(APPEND difference "first difference at line ${number}:\n  host:   ${h}\n  target: ${q}\n")
        break()
      endif()
      math(EXPR line "${line} + 1")
    endwhile()
  endif()
  message("${difference}")
  message(FATAL_ERROR "The output of ${shown} (${target_bytes} bytes compared, ${target_out}) differs from the "
                      "host's (${host_bytes} bytes, ${host_out}); see the difference above.")
endif()
message("The output of ${shown} is byte-identical to ${HOST_EXE} (${host_bytes} bytes).")
