irl_add_test(NAME learning_test SOURCES demonstrations_test.cpp maxent_test.cpp e_step_test.cpp optimizers_test.cpp irl_star_test.cpp gibbs_test.cpp stochastic_m_step_test.cpp episodes_test.cpp LIBS irl_core irl_domains)
target_include_directories(learning_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
