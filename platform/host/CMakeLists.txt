# irl::platform on POSIX: clock and output. Built for the host and for cross-compiled Linux.
add_library(irl_platform STATIC src/clock.cpp src/output.cpp)
add_library(irl::platform ALIAS irl_platform)
target_include_directories(irl_platform PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/platform/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(irl_platform PUBLIC irl_core)
target_compile_options(irl_platform PRIVATE ${IRL_STRICT_WARNINGS})
set_target_properties(irl_platform PROPERTIES EXPORT_NAME platform)

if(NOT IRL_TARGET STREQUAL "host")
  return()
endif()

# irl::host: files, threads and the Ceres-backed solvers; laptops and robot computers only.
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)

add_library(irl_host STATIC
  src/thread_pool.cpp
  src/host_mdp.cpp
  src/example.cpp
  src/io_file.cpp
  src/io_json.cpp
  src/io_csv.cpp
  src/lbfgs_m_step.cpp
  src/io_interaction.cpp
  src/io_transition_features.cpp
  src/ceres_feature_solver.cpp
  src/sparse_evaluation.cpp
  src/patrol.cpp
  src/png.cpp
)
add_library(irl::host ALIAS irl_host)
target_include_directories(irl_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(irl_host PUBLIC irl_platform irl_domains Threads::Threads PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen Ceres::ceres)
target_compile_options(irl_host PRIVATE ${IRL_WARNINGS} -Werror)
set_target_properties(irl_host PROPERTIES EXPORT_NAME host)
