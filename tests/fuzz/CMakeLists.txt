# Fuzzing of the host file readers. Each name below is a row of the table in readers.cpp, a
# seed corpus in corpus/<name>/, saved crash inputs in regressions/<name>/ and, optionally, a
# libFuzzer dictionary in dictionaries/<name>.dict. To add a reader, add its row to readers.cpp
# and its name here.
set(IRL_FUZZ_TARGETS mdp weights policy demonstrations transition_features interaction)

if(IRL_FUZZ)
  # irl_fuzz_<name>: a libFuzzer binary over one reader (the fuzz preset; run by scripts/fuzz).
  # The sanitizer and coverage flags come from the top-level IRL_FUZZ block.
  foreach(name IN LISTS IRL_FUZZ_TARGETS)
    add_executable(irl_fuzz_${name} readers.cpp)
    target_compile_definitions(irl_fuzz_${name} PRIVATE IRL_FUZZ_TARGET=${name})
    target_link_libraries(irl_fuzz_${name} PRIVATE irl_host)
    target_compile_options(irl_fuzz_${name} PRIVATE ${IRL_WARNINGS} -Werror)
    target_link_options(irl_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  return()
endif()

# The regression replay, in the ordinary host builds: every seed and every saved crash input
# goes through the same target code, without libFuzzer.
irl_add_test(NAME fuzz_replay_test SOURCES fuzz_replay_test.cpp readers.cpp LIBS irl_host)
list(JOIN IRL_FUZZ_TARGETS "," irl_fuzz_target_list)
target_compile_definitions(fuzz_replay_test PRIVATE IRL_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                    IRL_FUZZ_TARGET_LIST="${irl_fuzz_target_list}")
