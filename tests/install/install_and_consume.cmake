# cmake -P script: install, configure the consumer, build it, run it.
file(REMOVE_RECURSE ${IRL_SCRATCH})
set(prefix ${IRL_SCRATCH}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

run(${CMAKE_COMMAND} --install ${IRL_BUILD_DIR} --prefix ${prefix})
foreach(f include/irl/irl.hpp include/irl/platform/clock.hpp lib/cmake/irl/irlConfig.cmake lib/pkgconfig/irl.pc)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install is missing ${f}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${IRL_CONSUMER_SOURCE} -B ${IRL_SCRATCH}/build -G ${IRL_GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_CXX_FLAGS=${IRL_CONSUMER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${IRL_CONSUMER_FLAGS}")
run(${CMAKE_COMMAND} --build ${IRL_SCRATCH}/build)
run(${IRL_SCRATCH}/build/consumer)

# The pkg-config variant: the same main.cpp, compiled and linked with the flags of irl.pc.
find_program(IRL_PKG_CONFIG pkg-config)
if(IRL_PKG_CONFIG)
  run(${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/lib/pkgconfig IRL_PREFIX=${prefix}
      "CXXFLAGS=${IRL_CONSUMER_FLAGS}" sh ${IRL_CONSUMER_SOURCE}/build_with_pkg_config.sh
      ${IRL_SCRATCH}/consumer_pkg_config)
  run(${IRL_SCRATCH}/consumer_pkg_config)
else()
  message(STATUS "pkg-config not found; the pkg-config variant is not built")
endif()
