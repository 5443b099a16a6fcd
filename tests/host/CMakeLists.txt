# The host layer: containers, file readers and writers, and the irl program run as a process.
find_package(nlohmann_json 3.10 REQUIRED)

irl_add_test(NAME irl_host_io_test
  SOURCES host_mdp_test.cpp mdp_io_test.cpp weights_policy_io_test.cpp demonstrations_io_test.cpp
          transition_features_io_test.cpp sparse_evaluation_test.cpp interaction_io_test.cpp
  LIBS irl_host irl_domains)

irl_add_test(NAME irl_program_test SOURCES irl_program_test.cpp LIBS irl_host irl_domains nlohmann_json::nlohmann_json)
target_compile_definitions(irl_program_test PRIVATE IRL_PROGRAM="$<TARGET_FILE:irl>")
add_dependencies(irl_program_test irl)

add_test(NAME IrlProgram.ReadmeWalkthroughRuns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_walkthrough.sh $<TARGET_FILE:irl>
          ${CMAKE_CURRENT_BINARY_DIR}/readme_walkthrough)
set_tests_properties(IrlProgram.ReadmeWalkthroughRuns PROPERTIES LABELS irl_program_test)

# irl learn's stationary MaxEnt against tools/maxcausalent_reference.py, an independent numpy
# implementation, with Debian's Python (numpy comes with python3-matplotlib, which the set-up
# script installs).
find_program(IRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(IRL_NUMPY_MISSING 1)
if(IRL_SYSTEM_PYTHON)
  execute_process(COMMAND ${IRL_SYSTEM_PYTHON} -c "import numpy" RESULT_VARIABLE IRL_NUMPY_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(IRL_NUMPY_MISSING)
  message(STATUS "irl: no /usr/bin/python3 with numpy; the MaxCausalEnt reference test is not added")
else()
  add_test(NAME IrlProgram.StationaryMaxEntMeetsAnIndependentMaxCausalEnt
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/maxcausalent_reference_test.sh $<TARGET_FILE:irl> ${IRL_SYSTEM_PYTHON}
            ${PROJECT_SOURCE_DIR}/tools/maxcausalent_reference.py ${CMAKE_CURRENT_BINARY_DIR}/maxcausalent_reference)
  set_tests_properties(IrlProgram.StationaryMaxEntMeetsAnIndependentMaxCausalEnt PROPERTIES LABELS irl_program_test)
endif()

# The L-BFGS M-step on Ceres against the core's adaptive exponentiated gradient, and irl learn --mstep lbfgs.
irl_add_test(NAME irl_host_lbfgs_test SOURCES lbfgs_m_step_test.cpp LIBS irl_host irl_domains nlohmann_json::nlohmann_json)
target_include_directories(irl_host_lbfgs_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core ${PROJECT_SOURCE_DIR}/tests/learning)
target_compile_definitions(irl_host_lbfgs_test PRIVATE IRL_PROGRAM="$<TARGET_FILE:irl>")
add_dependencies(irl_host_lbfgs_test irl)

# The exact transition-feature program on Ceres against the core's solver.
irl_add_test(NAME irl_host_ceres_feature_test SOURCES ceres_feature_solver_test.cpp LIBS irl_host irl_domains)

irl_add_test(NAME irl_host_patrol_test SOURCES patrol_attempt_test.cpp LIBS irl_host irl_domains)
