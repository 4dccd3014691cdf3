# A generator that is not in contactfuse, joining its run job through the registry
# (include/contactfuse/generators/generator.hpp), built against the installed package:
#   cmake -S examples/palm_band_generator -B out -DCMAKE_PREFIX_PATH=/opt/contactfuse && cmake --build out
#   out/palm_band data/robot data/logs/force_touch.jsonl examples/palm_band_generator/run.yml
cmake_minimum_required(VERSION 3.25)
project(palm_band_generator CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(contactfuse 0.3 REQUIRED COMPONENTS io)  # the run job; it brings generators, model, core
add_executable(palm_band main.cpp palm_band_generator.cpp)
target_link_libraries(palm_band PRIVATE contactfuse::io)
