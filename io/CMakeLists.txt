# Readers and writers; cli/ is the hexcollapse program, the system's outer boundary.
add_library(hexc_io
  atomic_file.cpp
  vtu.cpp
)
add_library(hexcollapse::io ALIAS hexc_io)
target_include_directories(hexc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hexc_io PUBLIC hexc_engine PRIVATE hexc_warnings)

add_executable(hexcollapse cli/main.cpp cli/demo.cpp)
target_link_libraries(hexcollapse PRIVATE hexc_engine hexc_io hexc_warnings)
set_target_properties(hexcollapse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
