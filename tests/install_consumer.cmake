# Installs the build tree into a scratch prefix, builds tests/consumer against the installed
# package with find_package(latentslam), and runs it.
# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_consumer.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f bin/lslam-run bin/lslam-train include/latentslam/io/flight.h
          include/latentslam/infer/torch_threads.h lib/cmake/latentslam/latentslamConfig.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
# Under the sanitizers (tools/sanitize.sh) the consumer is instrumented like the libraries it links.
set(consumer_flags "")
if(SANITIZE)
  set(consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE}")
endif()
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/build" -G Ninja
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_flags})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer" "${WORK_DIR}/no-such-flight.h5")
if(NOT last_output MATCHES "rejected: .*no-such-flight.h5: does not exist" OR
   NOT last_output MATCHES "torch threads: 1")
  message(FATAL_ERROR "unexpected consumer output:\n${last_output}")
endif()
run("${prefix}/bin/lslam-run" --help)
# The Python module, where it was built: imported from the prefix alone, with the shipped model
# found under share/ (the build tree is not on the path).
file(GLOB module "${BUILD_DIR}/python/latentslam*.so")
if(module)
  file(GLOB_RECURSE installed "${prefix}/lib/python3/dist-packages/latentslam*.so")
  if(NOT installed)
    message(FATAL_ERROR "not installed: lib/python3/dist-packages/latentslam*.so")
  endif()
  run(${CMAKE_COMMAND} -E env "PYTHONPATH=${prefix}/lib/python3/dist-packages" ${PYTHON}
      -c "import latentslam as ls\nls.set_log_level('warn')\nprint(ls.__file__)\nprint(ls.Encoder().model)")
  if(NOT last_output MATCHES "^${prefix}/lib/python3/dist-packages/latentslam[^/]*[.]so\n${prefix}/share/latentslam/models/lab/model[.]pt\n$")
    message(FATAL_ERROR "unexpected output of the installed Python module:\n${last_output}")
  endif()
endif()
message(STATUS "consumer built against the installed package and ran:\n${last_output}")
