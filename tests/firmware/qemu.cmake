# Runs a firmware image under qemu-system-arm on the MPS2 AN500 (Cortex-M7) with semihosting.
# Included by the firmware test scripts.
#
# QEMU writes semihosting console output to its own stderr unless a character device is named,
# so a stdio chardev carries it to stdout; the serial ports and the monitor are off, so that
# stdout holds exactly what the firmware printed and stderr only QEMU's own messages.

# irl_run_qemu(QEMU <exe> ELF <image> STDOUT <file> STDERR <file> RESULT <var> [TIMEOUT <s>]
#              [ICOUNT])
# ICOUNT runs QEMU with `-icount shift=0`: virtual time advances one nanosecond per executed
# instruction, so the image's clock (SysTick) counts instructions.
function(irl_run_qemu)
  cmake_parse_arguments(ARG "ICOUNT" "QEMU;ELF;STDOUT;STDERR;RESULT;TIMEOUT" "" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_QEMU OR NOT EXISTS "${ARG_QEMU}")
    message(FATAL_ERROR "qemu-system-arm not found ('${ARG_QEMU}'); install Debian's qemu-system-arm.")
  endif()
  if(NOT EXISTS "${ARG_ELF}")
    message(FATAL_ERROR "firmware image ${ARG_ELF} does not exist; build it first.")
  endif()
  set(icount "")
  if(ARG_ICOUNT)
    set(icount -icount shift=0)
  endif()
  execute_process(
    COMMAND "${ARG_QEMU}" -M mps2-an500 ${icount} -nographic -monitor none -serial none
            -chardev stdio,id=semihosting,signal=off
            -semihosting-config enable=on,target=native,chardev=semihosting
            -kernel "${ARG_ELF}"
    INPUT_FILE /dev/null
    OUTPUT_FILE "${ARG_STDOUT}"
    ERROR_FILE "${ARG_STDERR}"
    RESULT_VARIABLE result
    TIMEOUT ${ARG_TIMEOUT})
  set(${ARG_RESULT} "${result}" PARENT_SCOPE)
endfunction()

# irl_print_file(<title> <file>): prints a file's contents for a failure report.
function(irl_print_file title file)
  if(EXISTS "${file}")
    file(READ "${file}" contents)
  else()
    set(contents "(missing)\n")
  endif()
  message("---- ${title} (${file}) ----\n${contents}---- end of ${title} ----")
endfunction()
