cmake_minimum_required(VERSION 3.20)
project(psofnn VERSION 0.1.0 LANGUAGES CXX)

option(PSOFNN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PSOFNN_BUILD_BENCHMARKS "Build the Google Benchmark binaries" OFF)
option(PSOFNN_BUILD_PYTHON "Build the pybind11 extension psofnn._core" OFF)
option(PSOFNN_BUILD_APPS "Build the standalone psofnn_rt executable" ON)
option(PSOFNN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(PSOFNN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen switches to its own aligned malloc, which the uninstrumented KDL library
  # would then free with plain free(); keep glibc's (already aligned) malloc on both sides.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

file(GLOB PSOFNN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/io/*.cpp)
add_library(psofnn_core STATIC ${PSOFNN_CORE_SOURCES})
add_library(psofnn::core ALIAS psofnn_core)
set_target_properties(psofnn_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(psofnn_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(psofnn_core
  PUBLIC Eigen3::Eigen ${orocos_kdl_LIBRARIES} OpenMP::OpenMP_CXX yaml-cpp
  PRIVATE ${urdfdom_LIBRARIES})
target_include_directories(psofnn_core PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_definitions(psofnn_core PUBLIC PSOFNN_VERSION="${PROJECT_VERSION}")
target_compile_options(psofnn_core PRIVATE -Wall -Wextra)
# The FNN's kernels are cloned for wider vector units; without contraction every clone rounds alike.
set_source_files_properties(cpp/src/fnn.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

if(PSOFNN_BUILD_APPS)
  add_subdirectory(cpp/apps)
endif()
if(PSOFNN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(PSOFNN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(PSOFNN_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
add_subdirectory(examples)
