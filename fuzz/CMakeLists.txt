# Fuzzers (STYLE.md practice 11). With HEXC_LIBFUZZER (clang): libFuzzer targets with ASan and UBSan,
# the engine instrumented for coverage. Otherwise the same code as seeded replay drivers, run by CTest.
add_executable(fuzz_mesh_ops fuzz_mesh_ops.cpp mesh_ops_fuzz.cpp start_meshes.cpp)
target_link_libraries(fuzz_mesh_ops PRIVATE hexc_engine hexc_warnings)
target_include_directories(fuzz_mesh_ops PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(fuzz_shift fuzz_shift.cpp)
target_link_libraries(fuzz_shift PRIVATE hexc_engine hexc_warnings)
target_include_directories(fuzz_shift PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(fuzz_collapse fuzz_collapse.cpp)
target_link_libraries(fuzz_collapse PRIVATE hexc_io hexc_engine hexc_warnings)
target_include_directories(fuzz_collapse PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(fuzz_complex fuzz_complex.cpp complex_fuzz.cpp)
target_link_libraries(fuzz_complex PRIVATE hexc_engine hexc_warnings)
target_include_directories(fuzz_complex PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(fuzz_remesh fuzz_remesh.cpp)
target_link_libraries(fuzz_remesh PRIVATE hexc_engine hexc_warnings)
target_include_directories(fuzz_remesh PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(HEXC_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HEXC_LIBFUZZER needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(HEXC_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  foreach(target fuzz_mesh_ops fuzz_complex fuzz_shift fuzz_collapse fuzz_remesh)
    target_compile_definitions(${target} PRIVATE HEXC_LIBFUZZER=1)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${HEXC_SANITIZERS})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer ${HEXC_SANITIZERS})
  endforeach()
  # Coverage feedback and sanitizers inside the engine too: that is the code under test. Everything
  # that links the engine (io, the cli) then needs the sanitizer and coverage runtimes as well.
  target_compile_options(hexc_engine PRIVATE -fsanitize=fuzzer-no-link ${HEXC_SANITIZERS})
  target_link_options(hexc_engine INTERFACE -fsanitize=fuzzer-no-link ${HEXC_SANITIZERS})
endif()

# (add_test is a no-op unless the top level called enable_testing(), i.e. HEXC_BUILD_TESTS.)
if(NOT HEXC_LIBFUZZER)
  add_test(NAME fuzz_mesh_ops_seeded COMMAND fuzz_mesh_ops --seed 1 --ops 100000)
  add_test(NAME fuzz_mesh_ops_seeded_ball COMMAND fuzz_mesh_ops --seed 2 --ops 100000 --shape ball)
  set_tests_properties(fuzz_mesh_ops_seeded fuzz_mesh_ops_seeded_ball PROPERTIES TIMEOUT 600)
  add_test(NAME fuzz_complex_seeded COMMAND fuzz_complex --seed 1 --cases 6)
  set_tests_properties(fuzz_complex_seeded PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION " 0 failed")
  add_test(NAME fuzz_shift_seeded COMMAND fuzz_shift --seed 1 --cases 4)
  set_tests_properties(fuzz_shift_seeded PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION " 0 failed")
  add_test(NAME fuzz_collapse_seeded COMMAND fuzz_collapse --seed 1 --cases 4 --max-blocks 12 --max-tets 1000)
  add_test(NAME fuzz_collapse_seeded_dry COMMAND fuzz_collapse --seed 2 --cases 40 --dry-run)
  # the same cases with the geometry pass (collapse/relax.hpp) after the collapses, checked after every shift
  add_test(NAME fuzz_collapse_seeded_relax COMMAND fuzz_collapse --seed 1 --cases 4 --max-blocks 12 --max-tets 1000 --relax)
  add_test(NAME fuzz_collapse_seeded_merges COMMAND fuzz_collapse --seed 5 --cases 8 --max-blocks 12 --max-tets 1000 --mixed-merges)
  set_tests_properties(fuzz_collapse_seeded fuzz_collapse_seeded_dry fuzz_collapse_seeded_relax fuzz_collapse_seeded_merges PROPERTIES TIMEOUT 600
                       PASS_REGULAR_EXPRESSION " 0 failed")
  add_test(NAME fuzz_remesh_seeded COMMAND fuzz_remesh --seed 1 --cases 3 --max-blocks 8 --max-tets 600)
  set_tests_properties(fuzz_remesh_seeded PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION " 0 failed")
endif()

# fuzz_reader: the .hexex reader (io/hexex.hpp) under malformed input. With HEXC_LIBFUZZER the reader's
# library (hexc_io) is instrumented too: it is the code under test.
add_executable(fuzz_reader fuzz_reader.cpp)
target_link_libraries(fuzz_reader PRIVATE hexc_io hexc_engine hexc_warnings)
target_include_directories(fuzz_reader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(HEXC_LIBFUZZER)  # fuzz_reader
  target_compile_definitions(fuzz_reader PRIVATE HEXC_LIBFUZZER=1)
  target_compile_options(fuzz_reader PRIVATE -fsanitize=fuzzer ${HEXC_SANITIZERS})
  target_link_options(fuzz_reader PRIVATE -fsanitize=fuzzer ${HEXC_SANITIZERS})
  target_compile_options(hexc_io PRIVATE -fsanitize=fuzzer-no-link ${HEXC_SANITIZERS})  # fuzz_reader
else()  # fuzz_reader: the seeded mutation driver in CTest
  add_test(NAME fuzz_reader_seeded COMMAND fuzz_reader --seed 1 --cases 10000)
  set_tests_properties(fuzz_reader_seeded PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION " 0 failed")
endif()  # fuzz_reader
