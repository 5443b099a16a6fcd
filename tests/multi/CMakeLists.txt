irl_add_test(NAME multi_test SOURCES interaction_test.cpp mirl_star_test.cpp multi_hidden_data_em_test.cpp LIBS irl_core irl_domains)
target_include_directories(multi_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
