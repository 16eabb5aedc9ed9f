add_executable(robot_basics robot_basics.cpp)
target_link_libraries(robot_basics PRIVATE psofnn::psofnn)
target_compile_definitions(robot_basics PRIVATE PSOFNN_DATA="${PROJECT_SOURCE_DIR}/data")
