# Small seeded versions of the experiment sweeps R1-R9 (docs/gallery/README.md): each asserts its claim
# on numbers. The resume tests run the irl_experiment program, kill it, and check that the rerun
# neither repeats nor loses a trial. The sweeps' code is included here as well as from bench/, so
# that these tests build in the sanitizer preset, which has no benchmarks.
include(${PROJECT_SOURCE_DIR}/bench/experiments/targets.cmake)

irl_add_test(NAME reproduction_test
  SOURCES reproduction_test.cpp results_file_test.cpp resume_test.cpp
  LIBS irl_experiments)
target_compile_definitions(reproduction_test PRIVATE IRL_EXPERIMENT_PROGRAM="$<TARGET_FILE:irl_experiment>")
add_dependencies(reproduction_test irl_experiment)

# tools/plot_experiment.py's t-tests (SciPy) against the values the C++ ones are held to above.
add_test(NAME PlotScript.TTestsMatchTheSweepsOwn
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_statistics_test.py)
set_tests_properties(PlotScript.TTestsMatchTheSweepsOwn PROPERTIES LABELS reproduction_test)
