# The C++ library, one object library per layer. A layer compiles against a staged include tree
# that holds only its own headers and those of the layers below it, so an upward include fails to
# compile (tests/cpp/check_layers.cmake shows it for every pair of layers).
set(PSOFNN_LAYERS common model algorithm trajectory learning control planning io)
set(PSOFNN_LAYERS ${PSOFNN_LAYERS} PARENT_SCOPE)
set(include_root ${CMAKE_CURRENT_SOURCE_DIR}/include/psofnn)
set(stage_root ${CMAKE_CURRENT_BINARY_DIR}/layers)

add_library(psofnn_core STATIC)
add_library(psofnn::psofnn ALIAS psofnn_core)
# Installed, the library is psofnn::psofnn as in this tree (psofnnConfig.cmake.in).
set_target_properties(psofnn_core PROPERTIES EXPORT_NAME psofnn)

set(visible "")
set(below "")
foreach(layer IN LISTS PSOFNN_LAYERS)
  list(APPEND visible ${layer})
  # The staged tree of this layer: psofnn/common.hpp and psofnn/<folder> of every visible layer.
  set(stage ${stage_root}/${layer}/psofnn)
  file(MAKE_DIRECTORY ${stage})
  file(CREATE_LINK ${include_root}/common.hpp ${stage}/common.hpp SYMBOLIC)
  foreach(folder IN LISTS visible)
    if(NOT folder STREQUAL "common")
      file(CREATE_LINK ${include_root}/${folder} ${stage}/${folder} SYMBOLIC)
    endif()
  endforeach()

  if(layer STREQUAL "common")
    set(sources ${CMAKE_CURRENT_SOURCE_DIR}/src/common.cpp)
  else()
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/*.cpp)
  endif()
  add_library(psofnn_${layer} OBJECT ${sources})
  set_target_properties(psofnn_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(psofnn_${layer} PUBLIC ${stage_root}/${layer} ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(psofnn_${layer} PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${below})
  target_compile_definitions(psofnn_${layer} PUBLIC PSOFNN_VERSION="${PROJECT_VERSION}")
  target_compile_options(psofnn_${layer} PRIVATE -Wall -Wextra)
  target_sources(psofnn_core PRIVATE $<TARGET_OBJECTS:psofnn_${layer}>)
  # The include directories this layer compiles with, for the layering check.
  file(GENERATE OUTPUT ${stage_root}/${layer}.includes
       CONTENT "$<JOIN:$<TARGET_PROPERTY:psofnn_${layer},INCLUDE_DIRECTORIES>,\n>\n")
  set(below psofnn_${layer})
endforeach()
target_link_libraries(psofnn_io PRIVATE yaml-cpp ZLIB::ZLIB)
target_include_directories(psofnn_io PRIVATE ${urdfdom_INCLUDE_DIRS})

# Users of the library (bindings, psofnn_rt, tests, benchmarks, examples) see every layer.
set_target_properties(psofnn_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(psofnn_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(psofnn_core
  PUBLIC Eigen3::Eigen ${orocos_kdl_LIBRARIES} OpenMP::OpenMP_CXX yaml-cpp
  PRIVATE ${urdfdom_LIBRARIES} ZLIB::ZLIB)
target_compile_definitions(psofnn_core PUBLIC PSOFNN_VERSION="${PROJECT_VERSION}")
# The FNN's kernels are cloned for wider vector units; without contraction every clone rounds alike.
set_source_files_properties(src/learning/fnn.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(PSOFNN_SANITIZE)
  # GCC 12 takes 230 s for this file under ASan + UBSan at -O1, 23 s under ASan alone and 62 s under
  # UBSan alone (both instrument its inlined Eigen blocks; without inlining the tests run 4 x slower):
  # the floating-point dynamics get ASan only, every other file both.
  set_source_files_properties(src/algorithm/dynamics.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined)
endif()

# `cmake --install`: the headers, the static library and a CMake package (find_package(psofnn)), in the
# component `devel`, which the Python wheel leaves out.
install(TARGETS psofnn_core EXPORT psofnnTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel)
install(DIRECTORY include/psofnn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel)
set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/psofnn)
install(EXPORT psofnnTargets NAMESPACE psofnn:: DESTINATION ${package_dir} COMPONENT devel)
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/psofnnConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/psofnnConfig.cmake INSTALL_DESTINATION ${package_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/psofnnConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/psofnnConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/psofnnConfigVersion.cmake
        DESTINATION ${package_dir} COMPONENT devel)
