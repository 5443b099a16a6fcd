# A project of someone else's that uses an installed irl (docs/packaging.md):
#   cmake -S docs/consumer -B build/consumer -DCMAKE_PREFIX_PATH=/where/irl/is/installed
#   cmake --build build/consumer && build/consumer/consumer
cmake_minimum_required(VERSION 3.25)
project(irl_consumer LANGUAGES CXX)
find_package(irl 0.1 REQUIRED)
add_executable(consumer main.cpp)
# irl::core is the header-only core (C++20, -ffp-contract=off come with it); irl::platform adds
# the clock behind DeadlineAfterSeconds.
target_link_libraries(consumer PRIVATE irl::core irl::platform)
