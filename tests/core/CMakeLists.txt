# The core's unit and property tests. They run on the host, under the sanitizers, and on aarch64
# under qemu.
irl_add_test(NAME core_math_test SOURCES math_test.cpp random_test.cpp LIBS irl_core)
irl_add_test(NAME core_mdp_test SOURCES mdp_test.cpp trajectory_test.cpp LIBS irl_core)
irl_add_test(NAME core_solvers_test
  SOURCES value_iteration_test.cpp soft_value_iteration_test.cpp policy_evaluation_test.cpp
          visitation_test.cpp metrics_test.cpp terminal_test.cpp
  LIBS irl_core irl_platform)

# Runs every core algorithm with malloc and operator new trapped: the count must stay zero.
# Built with the core's own flags (no exceptions, no RTTI, warnings as errors).
add_executable(core_no_allocation_test no_allocation_test.cpp)
target_link_libraries(core_no_allocation_test PRIVATE irl_core)
target_compile_options(core_no_allocation_test PRIVATE -fno-exceptions -fno-rtti ${IRL_STRICT_WARNINGS})
add_test(NAME core_no_allocation_test COMMAND core_no_allocation_test)
