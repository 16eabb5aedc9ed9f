find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
file(GLOB PSOFNN_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# No link-time optimization: it would only re-optimize the binding glue (the core's objects carry no
# LTO code) and it makes the link of _core the slowest step of the build.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_core ${PSOFNN_BINDING_SOURCES})
target_link_libraries(_core PRIVATE psofnn::psofnn)
install(TARGETS _core DESTINATION psofnn COMPONENT python)
# The robot presets (data/*.yaml) ship inside the package, where psofnn.robots and the loop configs find them.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION psofnn/data COMPONENT python FILES_MATCHING PATTERN "*.yaml")
