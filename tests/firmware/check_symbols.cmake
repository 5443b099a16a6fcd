# ctest script: a strict firmware image must not contain the heap, C++ exception support, static
# destructors registered at run time, or the printf family.
#   cmake -DNM=arm-none-eabi-nm -DELF=<image or object> [-DEXPECT=<names>] -P check_symbols.cmake
# Fails listing every forbidden symbol found (defined or undefined). With EXPECT (a list of
# symbol names), the roles turn round: the file is a canary that references forbidden symbols on
# purpose, and the script fails unless every name of EXPECT is found and reported as forbidden.
# That proves the list below catches them.
cmake_minimum_required(VERSION 3.25)

# Exact names.
set(forbidden
  # the C heap, newlib's reentrant forms and the break it grows with
  malloc free realloc calloc reallocf aligned_alloc posix_memalign memalign valloc pvalloc
  _malloc_r _free_r _realloc_r _calloc_r _memalign_r _sbrk _sbrk_r sbrk
  # C++ exceptions and their unwinder, and run-time registration of static destructors
  __cxa_throw __cxa_allocate_exception __cxa_free_exception __cxa_begin_catch __cxa_end_catch
  __cxa_rethrow __cxa_call_unexpected __gxx_personality_v0 __cxa_atexit atexit __aeabi_atexit)
# Name patterns: every operator new and delete (_Znw, _Zna, _Zdl, _Zda with any parameters:
# sized, nothrow, aligned), the unwinder (_Unwind_*, __aeabi_unwind_cpp_pr*), and the printf
# family with newlib's integer-only (i...) and reentrant (_..._r) forms.
set(forbidden_patterns
  "^_Zn[wa]" "^_Zd[la]" "^_Unwind_" "^__aeabi_unwind_cpp_pr"
  "^_?_?(v|s|f|sn|vs|vf|vsn|as|vas|d|vd)?i?printf(_r)?$" "^_s?v?f?i?printf_r$" "^_svfi?printf_r$")

if(NOT EXISTS "${ELF}")
  message(FATAL_ERROR "firmware image ${ELF} does not exist; build it first.")
endif()
execute_process(COMMAND "${NM}" "${ELF}" OUTPUT_VARIABLE symbols ERROR_VARIABLE errors
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${NM} ${ELF} failed (${result}): ${errors}")
endif()
string(REPLACE "\n" ";" lines "${symbols}")
set(found "")
set(found_names "")
set(count 0)
foreach(line IN LISTS lines)
  # "<address> <type> <name>", or "         U <name>" for an undefined symbol.
  if(line MATCHES "^[0-9a-fA-F ]* ([A-Za-z?-]) (.+)$")
    math(EXPR count "${count} + 1")
    set(name "${CMAKE_MATCH_2}")
    set(bad OFF)
    if(name IN_LIST forbidden)
      set(bad ON)
    else()
      foreach(pattern IN LISTS forbidden_patterns)
        if(name MATCHES "${pattern}")
          set(bad ON)
        endif()
      endforeach()
    endif()
    if(bad)
      list(APPEND found "${line}")
      list(APPEND found_names "${name}")
    endif()
  endif()
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "${NM} listed no symbols in ${ELF}.")
endif()

if(DEFINED EXPECT)
  set(missed "")
  foreach(name IN LISTS EXPECT)
    if(NOT name IN_LIST found_names)
      list(APPEND missed "${name}")
    endif()
  endforeach()
  if(missed)
    message(FATAL_ERROR "${ELF}: the check did not report these forbidden symbols: ${missed}")
  endif()
  list(LENGTH EXPECT expected)
  message("${ELF}: all ${expected} forbidden symbols the canary references were caught")
  return()
endif()

if(found)
  list(JOIN found "\n  " listing)
  message(FATAL_ERROR "${ELF} contains forbidden symbols (heap, exceptions, atexit or printf):\n  ${listing}")
endif()
message("${ELF}: ${count} symbols, none of: ${forbidden}, nor any matching ${forbidden_patterns}")
