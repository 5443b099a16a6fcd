# The experiment sweeps R1-R9, R16 and R18 (docs/gallery/README.md): a library of trial functions and the
# irl_experiment program. Included from bench/experiments and from tests/reproduction, so that a
# build without benchmarks (the sanitizer preset) still has what the reproduction tests need.
include_guard(GLOBAL)

add_library(irl_experiments STATIC
  ${CMAKE_CURRENT_LIST_DIR}/experiment.cpp
  ${CMAKE_CURRENT_LIST_DIR}/names.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_random_mdp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_fugitive.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_e_step.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_ball_sorting.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_m_step.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_patrol.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trials_multi.cpp
  ${CMAKE_CURRENT_LIST_DIR}/statistics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sweeps.cpp)
target_include_directories(irl_experiments PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(irl_experiments PUBLIC irl_core irl_domains irl_host)
target_compile_options(irl_experiments PRIVATE ${IRL_WARNINGS} -Werror)
# Results go to the build tree's experiments/ folder unless --out says otherwise.
target_compile_definitions(irl_experiments PRIVATE IRL_EXPERIMENTS_OUTPUT_DIR="${CMAKE_BINARY_DIR}/experiments")

add_executable(irl_experiment ${CMAKE_CURRENT_LIST_DIR}/main.cpp)
target_link_libraries(irl_experiment PRIVATE irl_experiments)
target_compile_options(irl_experiment PRIVATE ${IRL_WARNINGS} -Werror)
set_target_properties(irl_experiment PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/experiments)
