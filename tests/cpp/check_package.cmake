# The installed C++ package: installs the build tree into WORK/prefix, builds the README's C++ example
# against it from the out-of-tree project in package/ and runs it on a saved plan.
# Arguments: BUILD_DIR, CXX, EXAMPLE (a source file), PLAN, WORK.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT status EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${command} failed (${status}):\n${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/prefix --component devel)
foreach(file include/psofnn/psofnn.hpp lib/cmake/psofnn/psofnnConfig.cmake)
  if(NOT EXISTS ${WORK}/prefix/${file})
    message(FATAL_ERROR "the install has no ${file}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/package -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_PREFIX_PATH=${WORK}/prefix -DEXAMPLE_SOURCE=${EXAMPLE})
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/example ${PLAN})
message(STATUS "${output}")
if(NOT output MATCHES "first fault: none")
  message(FATAL_ERROR "the example's output does not report a run without a fault:\n${output}")
endif()
