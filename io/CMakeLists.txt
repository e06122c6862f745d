# Readers and writers; cli/ is the hexcollapse program, the system's outer boundary.
add_library(hexc_io
  atomic_file.cpp
  hexex.cpp
  hexmesh_out.cpp
  hexmesh_pipeline.cpp
  hexq.cpp
  refine.cpp
  vtu.cpp
  vtu_complex.cpp
)
add_library(hexcollapse::io ALIAS hexc_io)
# api/: the public API (api/hexcollapse.hpp), on top of the pipeline steps of hexmesh_pipeline.hpp.
target_sources(hexc_io PRIVATE api/hexcollapse.cpp)
set_target_properties(hexc_io PROPERTIES EXPORT_NAME io)
target_include_directories(hexc_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hexcollapse>)
target_link_libraries(hexc_io PUBLIC hexc_engine PRIVATE $<BUILD_INTERFACE:hexc_warnings>)
target_compile_definitions(hexc_io PRIVATE HEXC_VERSION="${PROJECT_VERSION}")

# The program's logic is a library so tests run it in-process (run_cli, run_demo); main.cpp only
# forwards argv.
add_library(hexc_cli
  cli/cli.cpp
  cli/demo.cpp
  cli/mesh_cmd.cpp
  cli/model_cmds.cpp
  cli/refine_cmd.cpp
  cli/quantize_cmd.cpp
  cli/collapse_cmd.cpp
)
target_include_directories(hexc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexc_cli PUBLIC hexc_io hexc_engine PRIVATE hexc_warnings)
target_compile_definitions(hexc_cli PRIVATE HEXC_VERSION="${PROJECT_VERSION}")

add_executable(hexcollapse cli/main.cpp)
target_link_libraries(hexcollapse PRIVATE hexc_cli hexc_warnings)
set_target_properties(hexcollapse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

install(TARGETS hexcollapse RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
