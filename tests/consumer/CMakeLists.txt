# A separate project that uses an installed hexcollapse the way a host pipeline would: find_package,
# link hexcollapse::io, run the public API (io/api/hexcollapse.hpp) on a model built from arrays.
# tests/consumer/run_consumer.cmake installs the build into a temporary prefix and builds this against it.
cmake_minimum_required(VERSION 3.25)
project(hexcollapse_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(hexcollapse 0.1 CONFIG REQUIRED)
add_executable(hexc_consumer main.cpp)
target_link_libraries(hexc_consumer PRIVATE hexcollapse::io)
