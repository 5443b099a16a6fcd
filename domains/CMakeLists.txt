# The worlds of the experiments (random MDPs, fugitive, ball sorting, patrol), above the core:
# header-only and under the core's rules (no allocation, exceptions, RTTI or I/O).
add_library(irl_domains INTERFACE)
add_library(irl::domains ALIAS irl_domains)
target_include_directories(irl_domains INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(irl_domains INTERFACE irl_core)
set_target_properties(irl_domains PROPERTIES EXPORT_NAME domains)

# Every domain header under the strictest flags, as for the core.
add_library(irl_domains_strict_check OBJECT src/strict_check.cpp)
target_link_libraries(irl_domains_strict_check PRIVATE irl_domains)
target_compile_options(irl_domains_strict_check PRIVATE -fno-exceptions -fno-rtti ${IRL_STRICT_WARNINGS})
