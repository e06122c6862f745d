cmake_minimum_required(VERSION 3.25)
project(hexcollapse VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Collapsing embedded cell complexes for safer hexahedral meshing")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HEXC_EXPENSIVE_CHECKS "Run the invariant checkers after every operator (debug and fuzz builds)" OFF)
option(HEXC_LIBFUZZER "Build fuzz targets against libFuzzer (clang only)" OFF)
option(HEXC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HEXC_BUILD_TESTS "Build the doctest suites" ON)

# Every dependency is a Debian package; nothing is downloaded at build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)        # libeigen3-dev
find_package(xtensor REQUIRED)                     # xtensor-dev
find_package(PkgConfig REQUIRED)
pkg_check_modules(GMPXX REQUIRED IMPORTED_TARGET gmpxx gmp)   # libgmp-dev
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)    # libtet1.5-dev
find_library(TETGEN_LIBRARY tet REQUIRED)
add_library(TetGen::tet UNKNOWN IMPORTED)
set_target_properties(TetGen::tet PROPERTIES IMPORTED_LOCATION "${TETGEN_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}"
                      INTERFACE_COMPILE_DEFINITIONS TETLIBRARY)

add_library(hexc_warnings INTERFACE)
target_compile_options(hexc_warnings INTERFACE -Wall -Wextra -pedantic)

add_subdirectory(engine)
add_subdirectory(io)
if(HEXC_BUILD_TESTS)
  find_package(doctest REQUIRED)                   # doctest-dev
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
if(HEXC_BUILD_BENCH)
  find_package(benchmark REQUIRED)                 # libbenchmark-dev
  add_subdirectory(bench)
endif()
