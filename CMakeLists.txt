cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config (pulled in by PCL) looks for MPI's C target.
project(contactfuse VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CONTACTFUSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CONTACTFUSE_BUILD_BENCH "Build the Google Benchmark binaries (needs OctoMap and PCL)" ON)
option(CONTACTFUSE_WITH_ROS "Read and write ROS 1 bags with rosbag (librosbag-dev) when it is found" ON)
# Sanitizers for every target: -DCONTACTFUSE_SANITIZE=address,undefined (or thread), in a build folder
# of its own (docs/architecture.md, "Sanitizers"). Debian's TBB, PCL and the rest are not instrumented.
set(CONTACTFUSE_SANITIZE "" CACHE STRING "sanitizers for every target, e.g. address,undefined; empty: none")
if(CONTACTFUSE_SANITIZE)
  add_compile_options(-fsanitize=${CONTACTFUSE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${CONTACTFUSE_SANITIZE})
endif()
# libFuzzer targets (tests/fuzz/, scripts/fuzz.sh): clang only; every target gets coverage
# instrumentation, the fuzz executables link libFuzzer's main.
option(CONTACTFUSE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(CONTACTFUSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CONTACTFUSE_FUZZ needs clang: CC=clang CXX=clang++ cmake ... (scripts/fuzz.sh does this)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(simdjson REQUIRED)
find_package(embree 3 REQUIRED)  # scene ray casting and closest points
find_package(urdfdom REQUIRED)   # robot descriptions
find_package(yaml-cpp REQUIRED)  # sphere models and sensor descriptions
find_package(tinyobjloader REQUIRED)  # object meshes
find_package(octomap REQUIRED)   # hypothesis spaces written as ColorOcTree files (and the seed's baseline in bench/)
find_package(CLI11 CONFIG REQUIRED)   # the command line (header-only; the CLI target only)
# .cfl logs: per-chunk zstd compression (libzstd-dev) and XXH3-64 checksums (libxxhash-dev). Linked by
# name, like PCL below, so the installed package needs no find module for them.
find_path(ZSTD_INCLUDE_DIR zstd.h REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_path(ASSIMP_INCLUDE_DIR assimp/Importer.hpp REQUIRED)  # STL, PLY, DAE meshes (libassimp-dev)
find_library(ASSIMP_LIBRARY assimp REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
# PCL (object tracking by ICP in the range generator, the convex hull (qhull) of a resting pose, and the
# benchmark baselines). Debian's PCL config
# pulls VTK, whose config needs MPI's C target: find MPI first. Link only the PCL libraries used.
find_package(MPI REQUIRED COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io search kdtree segmentation registration surface)

# Warnings for our own targets only. -Wno-restrict: GCC 12 reports std::string copies as overlapping
# memcpy at -O2 (GCC bug 105329), a false positive in libstdc++ headers.
add_library(contactfuse_warnings INTERFACE)
target_compile_options(contactfuse_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                      -Wno-sign-conversion $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# kernels/: pure functions over spans, no state, no I/O. src/: stateful components. include/: public API.
add_library(contactfuse
  kernels/grid/voxelize.cpp
  kernels/grid/reduce_by_slot.cpp
  kernels/fusion/union_find.cpp
  kernels/geometry/spheres.cpp
  src/util/report_once.cpp src/util/pcl_console.cpp
  src/core/morton_grid.cpp
  src/core/hypothesis_space.cpp src/core/expiry_queue.cpp
  src/core/cloud_validation.cpp
  src/core/condensation.cpp
  src/core/contact_tracker.cpp
  src/core/integrator.cpp
  src/io/fuse_log.cpp
  src/io/fuse_record_parser.cpp
  src/io/fuse_log_reader.cpp
  src/io/cfl_reader.cpp src/io/cfl_writer.cpp src/io/cfl_records.cpp src/io/cfl_value.cpp
  src/io/frame_writer.cpp
  src/streams/record_loop.cpp
  src/streams/fuse_stream.cpp src/streams/log_input.cpp src/streams/convert_stream.cpp
  src/core/types.cpp
  src/model/robot_model.cpp
  src/model/scene.cpp src/model/mesh_loading.cpp
  src/model/sensor_model.cpp
  src/generators/force_torque_generator.cpp
  src/generators/tactile_generator.cpp
  src/generators/surface_generators.cpp
  src/generators/simulator_generator.cpp
  src/generators/pose_refinement.cpp
  src/generators/range_generator.cpp src/generators/point_clusters.cpp
  src/generators/generator_set.cpp
  src/generators/surface_sampler.cpp
  src/io/run_config.cpp
  src/io/sensor_log.cpp
  src/io/bag_topics.cpp src/io/ros_bag_output.cpp
  src/io/space_export.cpp
  src/streams/generate_stream.cpp
  src/streams/batch_run.cpp
  src/sim/inverse_kinematics.cpp
  src/sim/contact_truth.cpp
  src/sim/noise.cpp
  src/sim/sensor_models.cpp
  src/sim/force_torque_model.cpp
  src/sim/tactile_model.cpp
  src/sim/depth_camera_model.cpp
  src/sim/segmentation.cpp
  src/sim/sphere_mesh.cpp
  src/sim/experiment_metrics.cpp
  src/sim/experiment_report.cpp
  src/sim/touch_planner.cpp
  src/sim/resting_pose.cpp
  src/sim/experiment_runner.cpp
)
target_include_directories(contactfuse
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernels ${CMAKE_CURRENT_SOURCE_DIR}/src ${urdfdom_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
# PCL's headers (and their Boost and FLANN) only where they are used. /usr/include is left out: as a
# plain -I it would break libstdc++'s #include_next.
set(contactfuse_pcl_includes ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM contactfuse_pcl_includes /usr/include)
set_source_files_properties(src/generators/range_generator.cpp src/io/sensor_log.cpp src/sim/resting_pose.cpp src/util/pcl_console.cpp PROPERTIES INCLUDE_DIRECTORIES "${contactfuse_pcl_includes}"
                            COMPILE_OPTIONS "-Wno-array-bounds")  # GCC 12 false positive inside PCL's Eigen code
target_link_libraries(contactfuse PUBLIC Eigen3::Eigen
                                  PRIVATE TBB::tbb nlohmann_json::nlohmann_json simdjson::simdjson ${urdfdom_LIBRARIES} yaml-cpp embree tinyobjloader::tinyobjloader ${OCTOMAP_LIBRARIES}
                                          pcl_common pcl_io pcl_registration pcl_surface zstd xxhash assimp
                                          $<BUILD_INTERFACE:contactfuse_warnings>)
add_library(contactfuse::contactfuse ALIAS contactfuse)

# Precompiled headers: Eigen and the standard library are most of what each file parses (7 of a test
# file's 11 s at -O3), and 2 cores parse them once per target instead of once per file. Off with
# -DCONTACTFUSE_PCH=OFF, to check that every file includes what it uses (layout.include_rules does not).
option(CONTACTFUSE_PCH "Precompile the headers most files include" ON)
set(contactfuse_pch_headers <algorithm> <cmath> <cstdint> <filesystem> <fstream> <limits> <map> <memory> <optional>
                            <sstream> <string> <utility> <vector> <Eigen/Core> <Eigen/Geometry>)
if(CONTACTFUSE_PCH)
  target_precompile_headers(contactfuse PRIVATE ${contactfuse_pch_headers})
  # Its own code-generation options (a precompiled header must be built with the same ones).
  set_source_files_properties(kernels/geometry/spheres.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()

# ROS 1 bags (docs/ros.md) through rosbag_storage, when Debian's librosbag-dev and the message packages
# are there; otherwise a stub that refuses bags with a message saying why. Debian's ROS CMake configs
# are a mix of catkin and ament and do not configure, so headers and libraries are found by hand. The
# one file that includes ROS is compiled as C++17: the generated message headers use
# std::allocator<void>::rebind, which C++20 removed.
set(contactfuse_ros_found OFF)
if(CONTACTFUSE_WITH_ROS)
  set(contactfuse_ros_includes)
  set(contactfuse_ros_missing)
  # Header → the folder to add (Debian keeps pluginlib and its ROS 2 helpers one level down).
  foreach(pair "rosbag/bag.h|" "sensor_msgs/PointCloud2.h|" "geometry_msgs/WrenchStamped.h|" "std_msgs/Float32MultiArray.h|"
               "visualization_msgs/MarkerArray.h|" "pluginlib/class_loader.hpp|pluginlib" "class_loader/class_loader.hpp|class_loader"
               "rcpputils/shared_library.hpp|rcpputils" "rcutils/types.h|rcutils" "ament_index_cpp/get_package_prefix.hpp|ament_index_cpp"
               "roslz4/lz4s.h|" "bzlib.h|")
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 header)
    list(LENGTH pair n)
    set(suffix "")
    if(n GREATER 1)
      list(GET pair 1 suffix)
    endif()
    string(MAKE_C_IDENTIFIER "CF_ROS_${header}" var)
    find_path(${var} ${header} PATH_SUFFIXES ${suffix})
    if(NOT ${var})
      list(APPEND contactfuse_ros_missing ${header})
    elseif(NOT ${var} STREQUAL "/usr/include")
      list(APPEND contactfuse_ros_includes ${${var}})
    endif()
  endforeach()
  set(contactfuse_ros_libraries)
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_filesystem roslz4 bz2)
    find_library(CF_ROS_LIB_${lib} ${lib})
    if(CF_ROS_LIB_${lib})
      list(APPEND contactfuse_ros_libraries ${CF_ROS_LIB_${lib}})
    else()
      list(APPEND contactfuse_ros_missing lib${lib})
    endif()
  endforeach()
  if(contactfuse_ros_missing)
    message(STATUS "contactfuse: no ROS bag support, missing ${contactfuse_ros_missing} (scripts/setup.sh installs librosbag-dev and the message packages)")
  else()
    set(contactfuse_ros_found ON)
  endif()
endif()
if(contactfuse_ros_found)
  add_library(contactfuse_rosbag OBJECT src/io/ros_bag_io.cpp src/io/ros_bag_check.cpp)
  set_target_properties(contactfuse_rosbag PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
  target_include_directories(contactfuse_rosbag PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_include_directories(contactfuse_rosbag SYSTEM PRIVATE ${contactfuse_ros_includes})
  target_link_libraries(contactfuse_rosbag PRIVATE contactfuse_warnings)
  target_sources(contactfuse PRIVATE $<TARGET_OBJECTS:contactfuse_rosbag>)
  target_link_libraries(contactfuse PRIVATE ${contactfuse_ros_libraries})
  message(STATUS "contactfuse: ROS bag support on")
else()
  target_sources(contactfuse PRIVATE src/io/ros_bag_unavailable.cpp)
endif()
# Position-independent, so that libcontactfuse.so below can take it in whole.
set_target_properties(contactfuse PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The C API (include/contactfuse/contactfuse.h) as libcontactfuse.so: the static library inside, and
# only the cf_* functions exported (src/capi/exports.map), so it can sit beside anything.
# Before 1.0 a minor version may change the ABI (cf_config grew in 0.2), so the soname is MAJOR.MINOR.
add_library(contactfuse_c SHARED src/capi/contactfuse_c.cpp)
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(contactfuse_soversion ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(contactfuse_soversion ${PROJECT_VERSION_MAJOR})
endif()
set_target_properties(contactfuse_c PROPERTIES OUTPUT_NAME contactfuse EXPORT_NAME c VERSION ${PROJECT_VERSION} SOVERSION ${contactfuse_soversion}
                                               CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                               LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/capi/exports.map)
target_include_directories(contactfuse_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
target_link_libraries(contactfuse_c PRIVATE contactfuse contactfuse_warnings)
target_link_options(contactfuse_c PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/capi/exports.map)
if(NOT CONTACTFUSE_SANITIZE)  # clang's sanitizer runtimes come with the executable, not the library
  target_link_options(contactfuse_c PRIVATE -Wl,--no-undefined)
endif()
target_compile_definitions(contactfuse_c PRIVATE CONTACTFUSE_VERSION="${PROJECT_VERSION}")
add_library(contactfuse::c ALIAS contactfuse_c)
# `#pragma omp simd` in the kernels: vectorisation hints only, no OpenMP runtime.
set_source_files_properties(kernels/geometry/spheres.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")

add_executable(contactfuse_cli src/cli/main.cpp src/cli/fuse_command.cpp src/cli/convert_command.cpp src/cli/generate_command.cpp src/cli/robot_command.cpp src/cli/experiment_command.cpp)
set_target_properties(contactfuse_cli PROPERTIES OUTPUT_NAME contactfuse)
target_include_directories(contactfuse_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(contactfuse_cli PRIVATE contactfuse CLI11::CLI11 contactfuse_warnings)
target_compile_definitions(contactfuse_cli PRIVATE CONTACTFUSE_VERSION="${PROJECT_VERSION}")
if(CONTACTFUSE_PCH)
  target_precompile_headers(contactfuse_cli PRIVATE ${contactfuse_pch_headers} <CLI/CLI.hpp>)
endif()

# The Python module `contactfuse` (pybind11, numpy), when Debian's pybind11-dev and python3-dev are
# there. Debian's interpreter first: its numpy and pytest are the ones scripts/setup.sh installs.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python3_Development.Module_FOUND)
  pybind11_add_module(contactfuse_python MODULE NO_EXTRAS src/python/contactfuse_py.cpp)  # no LTO: build time on 2 cores
  set_target_properties(contactfuse_python PROPERTIES OUTPUT_NAME contactfuse LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)
  target_include_directories(contactfuse_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
  target_link_libraries(contactfuse_python PRIVATE contactfuse)
  target_compile_definitions(contactfuse_python PRIVATE CONTACTFUSE_VERSION="${PROJECT_VERSION}")
  install(TARGETS contactfuse_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
else()
  message(STATUS "contactfuse: no pybind11-dev or python3-dev, so no Python module (scripts/setup.sh installs them)")
endif()

# Install: the library, its public headers, the CLI, and a CMake package, so that a frontend can
# find_package(contactfuse) and link contactfuse::contactfuse (C++, static) or contactfuse::c (the C
# API, libcontactfuse.so).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS contactfuse EXPORT contactfuseTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS contactfuse_c EXPORT contactfuseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS contactfuse_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/contactfuse DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT contactfuseTargets NAMESPACE contactfuse:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contactfuse)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfigVersion.cmake COMPATIBILITY SameMinorVersion)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfig.cmake [=[
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
# The static library's private dependencies must be found by whoever links it.
find_dependency(TBB)
find_dependency(nlohmann_json 3)
find_dependency(simdjson)
find_dependency(urdfdom)
find_dependency(yaml-cpp)
find_dependency(embree 3)
find_dependency(tinyobjloader)
find_dependency(octomap)
# PCL, zstd, xxhash and assimp are linked by library name (pcl_common, pcl_io, pcl_registration, pcl_surface), which the linker finds on its own:
# no find_package(PCL), and so no VTK and MPI, for whoever links contactfuse.
include(${CMAKE_CURRENT_LIST_DIR}/contactfuseTargets.cmake)
]=])
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contactfuse)

# The simulator that wrote the shipped sample sensor logs (data/logs/); a test checks they are current.
add_executable(make_sensor_logs data/tools/make_sensor_logs.cpp)
target_link_libraries(make_sensor_logs PRIVATE contactfuse contactfuse_warnings)

if(CONTACTFUSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CONTACTFUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CONTACTFUSE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
