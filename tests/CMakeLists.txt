# doctest suites. Data-driven tests find real inputs via $HEXCOLLAPSE_DATA (fallback ../shared/data).
add_executable(hexc_tests
  main.cpp
  test_local.cpp
  test_predicates.cpp
  test_mesh_build.cpp
  test_mesh_ops.cpp
  test_check_topology.cpp
)
target_link_libraries(hexc_tests PRIVATE hexc_engine doctest::doctest hexc_warnings)
include(doctest)
doctest_discover_tests(hexc_tests)
