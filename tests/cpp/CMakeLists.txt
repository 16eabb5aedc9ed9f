find_package(GTest REQUIRED)
include(GoogleTest)
# The tests' own code is compiled at -O1, which halves its compile time; the library they test keeps the
# build's flags.
set(PSOFNN_TEST_OPTIMIZATION -O1)
# Shared support (allocation counter, test robots) compiled once, linked into every binary.
add_library(psofnn_test_support OBJECT support.cpp robots.cpp)
target_compile_options(psofnn_test_support PRIVATE ${PSOFNN_TEST_OPTIMIZATION})
target_link_libraries(psofnn_test_support PUBLIC psofnn::psofnn GTest::gtest yaml-cpp)
target_compile_definitions(psofnn_test_support PUBLIC PSOFNN_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                                  PSOFNN_PRESETS="${PROJECT_SOURCE_DIR}/data")
# One binary per concept keeps incremental rebuilds small.
file(GLOB PSOFNN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${PSOFNN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE psofnn_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${PSOFNN_TEST_OPTIMIZATION})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
if(PSOFNN_SANITIZE)
  target_compile_definitions(psofnn_test_support PUBLIC PSOFNN_SANITIZED)
endif()
# The layering of cpp/CMakeLists.txt: no layer reaches a header above it; the umbrella has them all.
add_test(NAME Layering.HeadersReachOnlyTheirLayerAndBelow
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSTAGES=${PROJECT_BINARY_DIR}/cpp/layers
                 -DINCLUDE_ROOT=${PROJECT_SOURCE_DIR}/cpp/include "-DLAYERS=${PSOFNN_LAYERS}"
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layering -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
# Every ```cpp block of these pages is a whole program (docs/testing.md): extracted at configure time
# (a change to a page re-runs the configure step), compiled against the library and run in data/ with
# a saved plan as its argument.
set(PSOFNN_DOC_PAGES README.md docs/tutorial.md)
foreach(page ${PSOFNN_DOC_PAGES})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${page})
  file(READ ${PROJECT_SOURCE_DIR}/${page} rest)
  string(MAKE_C_IDENTIFIER ${page} stem)
  set(index 0)
  while(TRUE)
    string(FIND "${rest}" "\n```cpp\n" at)
    if(at EQUAL -1)
      break()
    endif()
    math(EXPR begin "${at} + 8")
    string(SUBSTRING "${rest}" ${begin} -1 rest)
    string(FIND "${rest}" "\n```" end)
    if(end EQUAL -1)
      message(FATAL_ERROR "${page}: a cpp block is never closed")
    endif()
    string(SUBSTRING "${rest}" 0 ${end} code)
    string(SUBSTRING "${rest}" ${end} -1 rest)
    math(EXPR index "${index} + 1")
    set(name doc_${stem}_${index})
    # configure_file rewrites the source only when the block changed, so a re-configure rebuilds nothing else.
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp.in "${code}\n")
    configure_file(${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp COPYONLY)
    add_executable(${name} ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
    target_link_libraries(${name} PRIVATE psofnn::psofnn)
    target_compile_options(${name} PRIVATE ${PSOFNN_TEST_OPTIMIZATION})
    add_test(NAME Docs.${stem}_cpp_block_${index}
             COMMAND ${name} ${PROJECT_SOURCE_DIR}/tests/data/plans/pso_nn_30x60_k4.yaml
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/data)
  endwhile()
  if(index EQUAL 0)
    message(FATAL_ERROR "${page}: no cpp block found (the docs' C++ test would test nothing)")
  endif()
endforeach()
# The README's first C++ example, built out of tree against the installed package (the sanitizers'
# flags would have to reach the user's project too, so not in that build).
if(NOT PSOFNN_SANITIZE)
  add_test(NAME Package.TheReadmeExampleBuildsAgainstTheInstalledPackage
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCXX=${CMAKE_CXX_COMPILER}
                   -DEXAMPLE=${CMAKE_CURRENT_BINARY_DIR}/doc_README_md_1.cpp
                   -DPLAN=${PROJECT_SOURCE_DIR}/tests/data/plans/pso_nn_30x60_k4.yaml
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package_test -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
endif()
