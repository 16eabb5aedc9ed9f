# A project outside the source tree that builds one program against the installed psofnn package,
# as a user's would: find_package(psofnn) and the target psofnn::psofnn.
cmake_minimum_required(VERSION 3.20)
project(psofnn_user LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(psofnn 0.1 REQUIRED CONFIG)
add_executable(example ${EXAMPLE_SOURCE})
target_link_libraries(example PRIVATE psofnn::psofnn)
