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

include(GNUInstallDirs)
add_library(hexc_warnings INTERFACE)
target_compile_options(hexc_warnings INTERFACE -Wall -Wextra -pedantic)

add_subdirectory(engine)
add_subdirectory(io)

# `cmake --install`: the headers, hexcollapse::engine / hexcollapse::io and a package config, so another
# project can find_package(hexcollapse CONFIG REQUIRED) (tests/consumer builds one), and the program.
include(CMakePackageConfigHelpers)
install(TARGETS hexc_engine hexc_io EXPORT hexcollapseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY engine/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hexcollapse FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY io/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hexcollapse/io FILES_MATCHING PATTERN "*.hpp"
        PATTERN cli EXCLUDE)
set(HEXC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hexcollapse)
install(EXPORT hexcollapseTargets NAMESPACE hexcollapse:: DESTINATION ${HEXC_CMAKE_DIR})
configure_package_config_file(io/api/hexcollapseConfig.cmake.in ${PROJECT_BINARY_DIR}/hexcollapseConfig.cmake
                              INSTALL_DESTINATION ${HEXC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hexcollapseConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hexcollapseConfig.cmake ${PROJECT_BINARY_DIR}/hexcollapseConfigVersion.cmake
        DESTINATION ${HEXC_CMAKE_DIR})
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
