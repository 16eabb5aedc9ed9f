find_package(GTest REQUIRED)
include(GoogleTest)
# Shared support (allocation counter, test robots) compiled once, linked into every binary.
add_library(psofnn_test_support OBJECT support.cpp robots.cpp)
target_link_libraries(psofnn_test_support PUBLIC psofnn::core GTest::gtest yaml-cpp)
target_compile_definitions(psofnn_test_support PUBLIC PSOFNN_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                                  PSOFNN_PRESETS="${PROJECT_SOURCE_DIR}/data")
# One binary per concept keeps incremental rebuilds small.
file(GLOB PSOFNN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${PSOFNN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE psofnn_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The layering of cpp/CMakeLists.txt: no layer reaches a header above it; the umbrella has them all.
add_test(NAME Layering.HeadersReachOnlyTheirLayerAndBelow
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSTAGES=${PROJECT_BINARY_DIR}/cpp/layers
                 -DINCLUDE_ROOT=${PROJECT_SOURCE_DIR}/cpp/include "-DLAYERS=${PSOFNN_LAYERS}"
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layering -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
