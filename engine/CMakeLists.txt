# The engine: one library, one folder per concept (core, mesh, check, synth, ...).
add_library(hexc_engine
  core/predicates.cpp
  mesh/tet_mesh.cpp
  mesh/ops_split.cpp
  mesh/ops_collapse.cpp
  mesh/tags.cpp
  mesh/subdivide.cpp
  check/check_topology.cpp
  check/check_tmesh.cpp
  check/checking_listener.cpp
  check/check_embedding.cpp
  synth/tetgen_shapes.cpp
  synth/tmesh_gen.cpp
  complex/complex.cpp
  complex/embedding.cpp
  complex/critical.cpp
  shift/shift.cpp
  param/transition.cpp
  param/charts.cpp
  param/singular.cpp
  build/build_complex.cpp
  igm/igm.cpp
  hex/hex_mesh.cpp
)
add_library(hexcollapse::engine ALIAS hexc_engine)
target_include_directories(hexc_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexc_engine PUBLIC Eigen3::Eigen PkgConfig::GMPXX PRIVATE TetGen::tet hexc_warnings)
if(HEXC_EXPENSIVE_CHECKS)
  target_compile_definitions(hexc_engine PUBLIC HEXC_EXPENSIVE_CHECKS=1)
endif()
