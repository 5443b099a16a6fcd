#!/bin/sh
# The consumer without CMake: the compiler and linker flags come from irl.pc (docs/packaging.md).
#   PKG_CONFIG_PATH=PREFIX/lib/pkgconfig sh build_with_pkg_config.sh OUTPUT
# IRL_PREFIX, when set, overrides the prefix written into irl.pc (an install moved after the
# build, e.g. `cmake --install build --prefix DIR`).
set -eu
here=$(dirname "$0")
flags=$(pkg-config ${IRL_PREFIX:+--define-variable=prefix="$IRL_PREFIX"} --cflags --libs irl)
# shellcheck disable=SC2086  # the flags are words
${CXX:-c++} -O2 ${CXXFLAGS:-} "$here/main.cpp" $flags -o "$1"
