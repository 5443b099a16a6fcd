# The core's unit and property tests. They run on the host, under the sanitizers, and on aarch64
# under qemu.
irl_add_test(NAME core_math_test SOURCES math_test.cpp random_test.cpp text_test.cpp LIBS irl_core irl_domains)
irl_add_test(NAME core_mdp_test SOURCES mdp_test.cpp trajectory_test.cpp LIBS irl_core irl_domains)
irl_add_test(NAME core_solvers_test
  SOURCES value_iteration_test.cpp soft_value_iteration_test.cpp policy_evaluation_test.cpp
          visitation_test.cpp metrics_test.cpp terminal_test.cpp
  LIBS irl_core irl_domains irl_platform)

# Runs every entry point of the core and the domains with the allocator trapped: the count must
# stay zero. One process per group, the trap armed before the group's first call. Built with the
# core's own flags (no exceptions, no RTTI, warnings as errors).
add_executable(core_no_allocation_test no_allocation_test.cpp)
target_link_libraries(core_no_allocation_test PRIVATE irl_core irl_domains)
target_compile_options(core_no_allocation_test PRIVATE -fno-exceptions -fno-rtti ${IRL_STRICT_WARNINGS})
foreach(group solvers sampling-and-metrics maxent hidden-data-em enumeration stochastic-m-steps irl-star
              transition-learning domains multi-agent trap-self-test)
  add_test(NAME core_no_allocation_test.${group} COMMAND core_no_allocation_test ${group})
  set_tests_properties(core_no_allocation_test.${group} PROPERTIES LABELS core_no_allocation_test)
endforeach()
# Without a group the program lists the groups and fails: a misspelt name cannot pass.
add_test(NAME core_no_allocation_test.unknown_group COMMAND core_no_allocation_test no-such-group)
set_tests_properties(core_no_allocation_test.unknown_group PROPERTIES WILL_FAIL TRUE LABELS core_no_allocation_test)
