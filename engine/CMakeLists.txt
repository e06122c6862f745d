# The engine: one library, one folder per concept (core, mesh, check, synth, ...).
add_library(hexc_engine
  core/predicates.cpp
  core/max_flow.cpp
  mesh/tet_mesh.cpp
  mesh/ops_split.cpp
  mesh/ops_collapse.cpp
  mesh/ops_flip.cpp
  mesh/tags.cpp
  mesh/subdivide.cpp
  mesh/spatial_sort.cpp
  check/check_topology.cpp
  check/check_tmesh.cpp
  check/checking_listener.cpp
  check/check_embedding.cpp
  synth/tetgen_shapes.cpp
  synth/tmesh_gen.cpp
  synth/ring.cpp
  complex/complex.cpp
  complex/embedding.cpp
  complex/critical.cpp
  shift/shift.cpp
  shift/arc_patch_shift.cpp
  shift/node_arc_patch_shift.cpp
  shift/node_merge.cpp
  shift/dome.cpp
  shift/collapse_embedding.cpp
  collapse/connectivity.cpp
  collapse/embedded.cpp
  collapse/bisect.cpp
  collapse/block_bisect.cpp
  collapse/collapse.cpp
  collapse/relax.cpp
  param/transition.cpp
  param/charts.cpp
  param/singular.cpp
  build/build_complex.cpp
  build/split_blocks.cpp
  igm/igm.cpp
  igm/optimize.cpp
  hex/hex_mesh.cpp
  remesh/remesh.cpp
)
add_library(hexcollapse::engine ALIAS hexc_engine)
# Installed as hexcollapse::engine (cmake/hexcollapseConfig.cmake.in); headers under include/hexcollapse,
# so "mesh/tet_mesh.hpp" resolves the same way in the build tree and in an installed prefix.
set_target_properties(hexc_engine PROPERTIES EXPORT_NAME engine)
target_include_directories(hexc_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hexcollapse>)
target_link_libraries(hexc_engine PUBLIC Eigen3::Eigen PkgConfig::GMPXX
                                  PRIVATE TetGen::tet $<BUILD_INTERFACE:hexc_warnings>)
if(HEXC_EXPENSIVE_CHECKS)
  target_compile_definitions(hexc_engine PUBLIC HEXC_EXPENSIVE_CHECKS=1)
endif()

# engine/quantize: integer arc lengths (issue 7). The integer programs go to GLPK (libglpk-dev, GPL-3;
# the default, license-compatible with the AGPL) or, with -DHEXC_ILP_SOLVER=cbc, to Cbc (coinor-libcbc-dev,
# EPL-1.0: not GPL-compatible, for local comparison only).
set(HEXC_ILP_SOLVER "glpk" CACHE STRING "integer program solver of engine/quantize: glpk or cbc")
set_property(CACHE HEXC_ILP_SOLVER PROPERTY STRINGS glpk cbc)
target_sources(hexc_engine PRIVATE
  quantize/entities.cpp
  quantize/block_geometry.cpp
  quantize/separation.cpp
  quantize/check_quantization.cpp
  quantize/quantize.cpp
)
if(HEXC_ILP_SOLVER STREQUAL "cbc")
  pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
  target_sources(hexc_engine PRIVATE quantize/ilp_cbc.cpp)
  target_link_libraries(hexc_engine PRIVATE PkgConfig::CBC)
elseif(HEXC_ILP_SOLVER STREQUAL "glpk")
  find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
  find_library(GLPK_LIBRARY glpk REQUIRED)
  # an imported target rather than the library's path, so the installed package finds it again on the
  # consumer's machine (cmake/hexcollapseConfig.cmake.in): Debian's libglpk-dev has no CMake config
  add_library(GLPK::glpk UNKNOWN IMPORTED)
  set_target_properties(GLPK::glpk PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")
  target_sources(hexc_engine PRIVATE quantize/ilp_glpk.cpp)
  target_link_libraries(hexc_engine PRIVATE GLPK::glpk)
else()
  message(FATAL_ERROR "HEXC_ILP_SOLVER must be glpk or cbc, not '${HEXC_ILP_SOLVER}'")
endif()
