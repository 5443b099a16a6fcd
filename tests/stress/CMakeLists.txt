# Numerical stress tests (rewards of 1e6, discount 0.999, near-deterministic and near-uniform
# transitions, fully hidden demonstrations, capacity overruns) and deadline tests on a fake clock
# for every solver and learner of the core. Core code only, so they also run on aarch64 under qemu.
irl_add_test(NAME stress_test
  SOURCES solvers_stress_test.cpp learners_stress_test.cpp dynamics_stress_test.cpp deadline_test.cpp
  LIBS irl_core irl_domains)
target_include_directories(stress_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core
                           ${PROJECT_SOURCE_DIR}/tests/learning ${PROJECT_SOURCE_DIR}/tests/dynamics)
