# A frontend that embeds contactfuse through its installed CMake package (see tests/install_check.cmake).
cmake_minimum_required(VERSION 3.25)
project(contactfuse_consumer C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(contactfuse 0.3 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE contactfuse::contactfuse)
# The C API through the same package: contactfuse::c is libcontactfuse.so.
add_executable(consumer_c consumer_c.c)
target_link_libraries(consumer_c PRIVATE contactfuse::c)
# The C robot loop: contactfuse::c_pipeline is libcontactfuse_pipeline.so (pipeline.h).
add_executable(consumer_c_pipeline consumer_c_pipeline.c)
target_link_libraries(consumer_c_pipeline PRIVATE contactfuse::c_pipeline)
