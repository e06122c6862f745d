# CTest driver of the consumer test (tests/CMakeLists.txt: consumer.find_package): cmake -P with
#   BIN (the main build), SRC (tests/consumer), WORK (a scratch dir), GENERATOR, CXX, CXX_FLAGS, LINK_FLAGS.
# Installs BIN into WORK/prefix (cmake --install: copies, builds nothing), configures tests/consumer
# against it with find_package(hexcollapse CONFIG REQUIRED), builds it with the main build's compiler and
# flags (the sanitizer runtime must match) and runs it. Any failing step fails the test.
foreach(v BIN SRC WORK GENERATOR CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_consumer.cmake: -D${v}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

step(${CMAKE_COMMAND} --install "${BIN}" --prefix "${WORK}/prefix")
step(${CMAKE_COMMAND} -S "${SRC}" -B "${WORK}/build" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=None
     "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
     "-DCMAKE_PREFIX_PATH=${WORK}/prefix" -DCMAKE_FIND_PACKAGE_PREFER_CONFIG=ON)
step(${CMAKE_COMMAND} --build "${WORK}/build" -j2)
step("${WORK}/build/hexc_consumer")
file(REMOVE_RECURSE "${WORK}")
