# Install headers, libraries and the CMake package so that another project can
# find_package(irl) and link irl::core, irl::domains (and, on a host, irl::platform and irl::host).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/domains/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/platform/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(irl_export_targets irl_core irl_domains irl_platform)
if(IRL_TARGET STREQUAL "baremetal")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/platform/baremetal/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/platform/baremetal/mps2_an500.ld DESTINATION ${CMAKE_INSTALL_LIBDIR}/irl)
endif()
if(TARGET irl_host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/platform/host/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  list(APPEND irl_export_targets irl_host)
  set(IRL_PACKAGE_HAS_HOST ON)
else()
  set(IRL_PACKAGE_HAS_HOST OFF)
endif()

install(TARGETS ${irl_export_targets} EXPORT irlTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT irlTargets NAMESPACE irl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irl)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/irlConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/irlConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/irlConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/irlConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/irlConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irl)

configure_file(${PROJECT_SOURCE_DIR}/cmake/irl.pc.in ${CMAKE_CURRENT_BINARY_DIR}/irl.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/irl.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
