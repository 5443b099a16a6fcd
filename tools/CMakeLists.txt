# The `irl` command-line program (docs/quickstart.md and docs/algorithms.md). CLI11 is header-only, in the
# system include path.
include(GNUInstallDirs)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(irl irl/main.cpp irl/commands.cpp)
target_link_libraries(irl PRIVATE irl_host irl_domains nlohmann_json::nlohmann_json)
target_compile_options(irl PRIVATE ${IRL_WARNINGS} -Werror)
install(TARGETS irl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
