# The documentation's programs and commands, built and run so that the docs cannot drift from the
# code: every docs/examples/*.cpp is built against the in-tree targets with the project's
# warnings, and the tests run them (and the quick start's `$ irl ...` lines) on the files that
# `irl example` writes.
file(GLOB IRL_DOC_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/examples/*.cpp)
foreach(source ${IRL_DOC_EXAMPLES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(docs_${name} ${source})
  target_link_libraries(docs_${name} PRIVATE irl_host)
  target_compile_options(docs_${name} PRIVATE ${IRL_WARNINGS} -Werror)
  set_target_properties(docs_${name} PROPERTIES OUTPUT_NAME ${name})
endforeach()

# docs/api.md: learn_from_file prints the weights that `irl learn --algorithm hdem-exact
# --restarts 5` learns from the same files.
add_test(NAME docs_learn_from_file_matches_irl_learn
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/learn_from_file_test.sh $<TARGET_FILE:irl>
          $<TARGET_FILE:docs_learn_from_file> ${CMAKE_CURRENT_BINARY_DIR}/learn_from_file_scratch)
set_tests_properties(docs_learn_from_file_matches_irl_learn PROPERTIES LABELS docs)

# docs/quickstart.md: every "$ " line runs, in order, and prints what the document shows after it
# (numbers to 1e-6; times and progress lines aside). Debian's Python, as the set-up script installs.
add_test(NAME docs_quickstart_commands_print_what_it_shows
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py ${PROJECT_SOURCE_DIR}/docs/quickstart.md
          ${CMAKE_CURRENT_BINARY_DIR}/quickstart_scratch --path $<TARGET_FILE_DIR:irl> --min 20)
set_tests_properties(docs_quickstart_commands_print_what_it_shows PROPERTIES LABELS docs)

# README.md: after the demo's steps (scripts/demo-steps, what `scripts/run-demo` runs into
# build/demo), every line of the "## After that" block runs as shown, from a directory whose
# build/host-release is this build. Needs the benchmarks, so not in the sanitizer presets.
if(IRL_BUILD_BENCHMARKS)
  add_test(NAME docs_readme_commands_run
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py ${PROJECT_SOURCE_DIR}/README.md
            ${CMAKE_CURRENT_BINARY_DIR}/readme_scratch --block-after "## After that" --min 5
            --link build/host-release=${CMAKE_BINARY_DIR}
            "--setup=bash ${PROJECT_SOURCE_DIR}/scripts/demo-steps build/host-release/tools/irl build/demo")
  set_tests_properties(docs_readme_commands_run PROPERTIES LABELS docs TIMEOUT 600)
endif()

# docs/patrol.md: its `$ irl patrol` commands (with --no-clock, so the same on every machine).
add_test(NAME docs_patrol_commands_print_what_it_shows
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py ${PROJECT_SOURCE_DIR}/docs/patrol.md
          ${CMAKE_CURRENT_BINARY_DIR}/patrol_scratch --path $<TARGET_FILE_DIR:irl> --min 3)
set_tests_properties(docs_patrol_commands_print_what_it_shows PROPERTIES LABELS docs)

# firmware_demo/README.md: its `$ irl_patrol_onboard` command on the host.
add_test(NAME docs_firmware_demo_commands_print_what_it_shows
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py ${PROJECT_SOURCE_DIR}/firmware_demo/README.md
          ${CMAKE_CURRENT_BINARY_DIR}/firmware_demo_scratch --path $<TARGET_FILE_DIR:irl_patrol_onboard> --min 1)
set_tests_properties(docs_firmware_demo_commands_print_what_it_shows PROPERTIES LABELS docs)
