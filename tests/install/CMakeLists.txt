# Installs this build into a scratch prefix, then configures, builds and runs the consumer
# project of docs/consumer (docs/packaging.md), which finds it with find_package(irl) and links
# irl::core and irl::platform, and builds the same main.cpp again with the flags of irl.pc. In a
# sanitizer build the installed library is instrumented, so the consumer is built the same way.
add_test(NAME install_consumer_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DIRL_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DIRL_CONSUMER_SOURCE=${PROJECT_SOURCE_DIR}/docs/consumer
    -DIRL_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch
    -DIRL_GENERATOR=${CMAKE_GENERATOR}
    -DIRL_CONSUMER_FLAGS=$<$<BOOL:${IRL_SANITIZE}>:-fsanitize=address,undefined>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
