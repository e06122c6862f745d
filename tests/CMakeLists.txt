# doctest suites. Data-driven tests find real inputs via $HEXCOLLAPSE_DATA (fallback ../shared/data).
add_executable(hexc_tests
  main.cpp
  test_local.cpp
  test_predicates.cpp
  test_max_flow.cpp
  test_mesh_build.cpp
  test_mesh_ops.cpp
  test_check_topology.cpp
  test_check_tmesh.cpp
  test_complex.cpp
  test_embedding.cpp
  test_critical.cpp
  test_shift.cpp
  test_arc_patch_shift.cpp
  test_shift_derefine.cpp
  test_shift_fans.cpp
  test_collapse_embedding.cpp
  test_collapse.cpp
  test_relax.cpp
  test_bisect.cpp
  test_tmesh_gen.cpp
  test_build.cpp
  test_build_tmesh.cpp
  test_param.cpp
  test_split_blocks.cpp
  test_remesh.cpp
)
target_link_libraries(hexc_tests PRIVATE hexc_engine doctest::doctest hexc_warnings)
# Suites with real inputs find them via $HEXCOLLAPSE_DATA, else <repo>/../shared/data (test_files.hpp).
target_compile_definitions(hexc_tests PRIVATE HEXC_REPO_ROOT="${PROJECT_SOURCE_DIR}")
include(doctest)
doctest_discover_tests(hexc_tests)

# io/ and the hexcollapse program: in-process suites, then the installed-style command lines.
target_sources(hexc_tests PRIVATE test_io.cpp)
target_link_libraries(hexc_tests PRIVATE hexc_io hexc_cli)
add_test(NAME cli.help COMMAND hexcollapse --help)
add_test(NAME cli.demo_help COMMAND hexcollapse demo --help)
# A usage error must both fail (exit 2, not 0) and say what was wrong; one property cannot check both.
add_test(NAME cli.unknown_command COMMAND hexcollapse frobnicate)
add_test(NAME cli.unknown_command_message COMMAND hexcollapse frobnicate)
add_test(NAME cli.bad_value COMMAND hexcollapse demo --tets abc)
add_test(NAME cli.bad_value_message COMMAND hexcollapse demo --tets abc)
add_test(NAME cli.demo COMMAND hexcollapse demo --stress --tets 2000 --rounds 1)
add_test(NAME cli.demo_collapse COMMAND hexcollapse demo --tets 1500 -o cli_demo)
set_tests_properties(cli.unknown_command cli.bad_value PROPERTIES WILL_FAIL TRUE)
set_tests_properties(cli.unknown_command_message PROPERTIES PASS_REGULAR_EXPRESSION "unknown command 'frobnicate'")
set_tests_properties(cli.bad_value_message PROPERTIES PASS_REGULAR_EXPRESSION "invalid value 'abc' for --tets")
set_tests_properties(cli.demo PROPERTIES PASS_REGULAR_EXPRESSION "check_topology +\\+ check_embedding valid" TIMEOUT 300)
set_tests_properties(cli.demo_collapse PROPERTIES PASS_REGULAR_EXPRESSION "zero left      0.*\ncollapsed" TIMEOUT 300)
set_tests_properties(cli.help cli.demo_help cli.unknown_command cli.unknown_command_message cli.bad_value
                     cli.bad_value_message cli.demo cli.demo_collapse PROPERTIES LABELS cli)

# io/hexex: the .hexex reader and writer; its data-driven case loads every MC3D sample.
target_sources(hexc_tests PRIVATE test_hexex.cpp)

# io/hexq and io/vtu_complex: quantization files and the complex as one .vtu; the data-driven case finds the
# reference quantizations like test_hexex finds the samples.
target_sources(hexc_tests PRIVATE test_hexq.cpp)

# hexcollapse generate / info, in-process: the generated model reads back valid; corrupted files fail.
target_sources(hexc_tests PRIVATE test_cli_model.cpp)

# engine/mesh/subdivide and io/refine: 1:8 refinement (tables, exact midpoints, walls/features, a real sample)
# and every path of `hexcollapse refine`.
target_sources(hexc_tests PRIVATE test_refine.cpp)

# engine/quantize: hand-made T-meshes (separation that rounding breaks, a feature plane near the boundary,
# invalid imports), generated T-meshes, and the 13 MC3D samples with the reference quantizations.
target_sources(hexc_tests PRIVATE test_quantize.cpp test_quantize_samples.cpp test_collapse_samples.cpp)
# engine/igm and engine/hex: the blockwise integer-grid map, hex extraction, the hex writers, `hexcollapse
# mesh`, and the zero-free shared samples under their reference quantizations.
target_sources(hexc_tests PRIVATE test_igm.cpp test_igm_collapsed.cpp test_igm_local.cpp test_igm_optimize.cpp test_hex.cpp test_pipeline.cpp)

# The installed package, from outside: tests/consumer is a separate CMake project configured against
# `cmake --install` of this build into a scratch prefix (find_package(hexcollapse CONFIG REQUIRED), link
# hexcollapse::io) and built with this build's compiler and flags (sanitizers included); it runs the public
# API (io/api/hexcollapse.hpp) on a model built from arrays. Nothing of the main project is rebuilt.
string(TOUPPER "${CMAKE_BUILD_TYPE}" hexc_bt)
add_test(NAME consumer.find_package
         COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${hexc_bt}}"
                 "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer.find_package PROPERTIES LABELS consumer TIMEOUT 300)
