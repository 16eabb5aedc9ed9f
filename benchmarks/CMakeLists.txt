find_package(benchmark REQUIRED)
# Every bench_*.cpp is its own Google Benchmark binary, linked with the core (and so with KDL).
file(GLOB PSOFNN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${PSOFNN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE psofnn::psofnn benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE PSOFNN_DATA="${PROJECT_SOURCE_DIR}/data")
endforeach()
