# Google Benchmark suites. Run one with --benchmark_format=json (or --benchmark_out=FILE
# --benchmark_out_format=json); every suite reports work per second as counters.
find_package(benchmark REQUIRED)

function(irl_add_benchmark NAME)
  add_executable(${NAME} ${ARGN})
  target_link_libraries(${NAME} PRIVATE irl_core irl_domains irl_platform benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(${NAME} PRIVATE ${IRL_WARNINGS} -Werror)
  if(IRL_BUILD_TESTS)
    # Keeps the suite building and running; the figures come from full runs, not from ctest.
    add_test(NAME ${NAME}_runs COMMAND ${NAME} --benchmark_min_time=0.001 --benchmark_format=json)
  endif()
endfunction()

irl_add_benchmark(solvers_benchmark core/solvers_benchmark.cpp)
irl_add_benchmark(sampler_benchmark core/sampler_benchmark.cpp)
irl_add_benchmark(learning_benchmark learning/learning_benchmark.cpp)
irl_add_benchmark(dynamics_benchmark dynamics/dynamics_benchmark.cpp)
# L-BFGS on Ceres beside AEG; the host layer is not in irl_add_benchmark's libraries.
irl_add_benchmark(lbfgs_benchmark learning/lbfgs_benchmark.cpp)
target_link_libraries(lbfgs_benchmark PRIVATE irl_host)
add_subdirectory(experiments)
# mIRL*+Int on the patrol map, through the experiments' trial (bench/experiments).
irl_add_benchmark(multi_benchmark learning/multi_benchmark.cpp)
target_link_libraries(multi_benchmark PRIVATE irl_experiments)
# The patrol observer's decision (learn, predict, plan) through the host layer's attempt.
irl_add_benchmark(patrol_benchmark learning/patrol_benchmark.cpp)
target_link_libraries(patrol_benchmark PRIVATE irl_host)
