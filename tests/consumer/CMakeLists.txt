# A frontend that embeds contactfuse through its installed CMake package (see tests/install_check.cmake).
cmake_minimum_required(VERSION 3.25)
project(contactfuse_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(contactfuse 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE contactfuse::contactfuse)
