# psofnn_rt: the loop config runner with no Python (CLI11 is header-only: Debian libcli11-dev).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_executable(psofnn_rt psofnn_rt.cpp)
target_include_directories(psofnn_rt PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(psofnn_rt PRIVATE psofnn::psofnn yaml-cpp)
target_compile_options(psofnn_rt PRIVATE -Wall -Wextra)
if(SKBUILD)
  # pip install: next to the `psofnn` command in the environment's scripts folder (bin/ of a venv);
  # it finds the package's presets from there, never in this source tree.
  install(TARGETS psofnn_rt RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
else()
  target_compile_definitions(psofnn_rt PRIVATE PSOFNN_DATA="${PROJECT_SOURCE_DIR}/data")
  install(TARGETS psofnn_rt RUNTIME DESTINATION bin)
endif()

# tests/cpp/test_rt_app runs this executable: build it first. The test target is defined later
# (tests/cpp comes after this folder), hence the deferred call.
function(psofnn_rt_test_dependency)
  if(TARGET test_rt_app)
    add_dependencies(test_rt_app psofnn_rt)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL psofnn_rt_test_dependency)
