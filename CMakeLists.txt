cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config (pulled in by PCL) looks for MPI's C target.
project(contactfuse VERSION 0.3.0 LANGUAGES C CXX)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for scripts/tidy.sh (clang-tidy)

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
# libFuzzer targets (tests/fuzz/, scripts/fuzz.sh): clang only. The code they fuzz (the library's
# layers, the C libraries and the Python modules) gets coverage instrumentation, and the fuzz
# executables link libFuzzer's main; the test programs' own code does not (see the end of this file).
option(CONTACTFUSE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(CONTACTFUSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CONTACTFUSE_FUZZ needs clang: CC=clang CXX=clang++ cmake ... (scripts/fuzz.sh does this)")
  endif()
endif()

include(GNUInstallDirs)
# ROS bags, the Python package and the tests that need python3-rosbag are optional: a machine without
# them builds the rest and says what it left out. CI (scripts/test.sh, scripts/check.sh) requires
# them all, so that a missing package fails the run instead of dropping tests.
option(CONTACTFUSE_REQUIRE_ALL "Fail to configure when an optional component (ROS bags, Python) cannot be built" OFF)
function(contactfuse_optional_missing what)
  if(CONTACTFUSE_REQUIRE_ALL)
    message(FATAL_ERROR "contactfuse: ${what}; CONTACTFUSE_REQUIRE_ALL is on (scripts/setup.sh installs every package)")
  endif()
  message(STATUS "contactfuse: ${what}")
endfunction()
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
# FLANN's k-d tree (header-only; generators/serial_kdtree): its index's unused save and load need lz4.
find_path(FLANN_INCLUDE_DIR flann/algorithms/kdtree_single_index.h REQUIRED)
find_library(LZ4_LIBRARY lz4 REQUIRED)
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

# The library by layer (docs/architecture.md, "Targets"). Each layer is a static library that links
# the one below it, so a frontend takes only what it uses:
#   contactfuse::core        kernels/, src/util, src/core: the hypothesis space, fusion, condensation,
#                            tracking. Eigen and oneTBB only.
#   contactfuse::model       robots, scenes, meshes, sensor descriptions: + urdfdom, yaml-cpp, Embree,
#                            tinyobjloader, Assimp
#   contactfuse::generators  the hypothesis generators: + PCL (ICP)
#   contactfuse::io          log formats, exports and the streams behind the verbs: + simdjson,
#                            nlohmann_json, zstd, xxhash, OctoMap, PCL io
#   contactfuse::ros         ROS 1 bags (rosbag), or a stub that refuses them when ROS is not there
#   contactfuse::sim         the simulated experiment (Table 4.1)
#   contactfuse::contactfuse all of them
# Static libraries take only the object files a program uses: the C library below, which fuses
# clouds, loads no PCL, Embree or ROS (tests/capi/loaded_libraries_check.sh).
set(contactfuse_layer_targets contactfuse_core contactfuse_model contactfuse_generators contactfuse_ros contactfuse_io contactfuse_sim)
add_library(contactfuse_core STATIC
  kernels/grid/voxelize.cpp
  kernels/grid/reduce_by_slot.cpp
  kernels/fusion/union_find.cpp
  kernels/geometry/spheres.cpp
  src/util/report_once.cpp
  src/util/whole_file.cpp
  src/core/morton_grid.cpp
  src/core/hypothesis_space.cpp src/core/expiry_queue.cpp
  src/core/cloud_validation.cpp
  src/core/condensation.cpp
  src/core/contact_tracker.cpp
  src/core/integrator.cpp
  src/core/types.cpp)
target_link_libraries(contactfuse_core PUBLIC Eigen3::Eigen PRIVATE TBB::tbb)
add_library(contactfuse_model STATIC
  src/model/robot_model.cpp
  src/model/scene.cpp src/model/mesh_loading.cpp
  src/model/sensor_model.cpp)
target_include_directories(contactfuse_model PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(contactfuse_model PUBLIC contactfuse_core
                                        PRIVATE ${urdfdom_LIBRARIES} yaml-cpp embree tinyobjloader::tinyobjloader assimp)
add_library(contactfuse_generators STATIC
  src/util/pcl_console.cpp
  src/generators/force_torque_generator.cpp
  src/generators/steady_wrench.cpp
  src/generators/wrench_bias.cpp
  src/generators/tactile_generator.cpp
  src/generators/surface_generators.cpp
  src/generators/simulator_generator.cpp
  src/generators/pose_refinement.cpp
  src/generators/range_generator.cpp src/generators/point_clusters.cpp src/generators/serial_kdtree.cpp
  src/generators/generator_set.cpp
  src/generators/surface_sampler.cpp
  src/generators/generator_registry.cpp
  src/generators/builtin_generators.cpp)
# lz4 by path, as zstd and xxhash, so that the installed package needs no FLANN target.
target_link_libraries(contactfuse_generators PUBLIC contactfuse_model PRIVATE TBB::tbb pcl_common pcl_search pcl_kdtree pcl_registration ${LZ4_LIBRARY})
target_include_directories(contactfuse_generators PRIVATE ${FLANN_INCLUDE_DIR})
add_library(contactfuse_io STATIC
  src/io/fuse_log.cpp
  src/io/fuse_record_parser.cpp
  src/io/fuse_log_reader.cpp
  src/io/cfl_reader.cpp src/io/cfl_writer.cpp src/io/cfl_records.cpp src/io/cfl_value.cpp
  src/io/frame_writer.cpp
  src/io/run_config.cpp
  src/io/sensor_log.cpp
  src/io/sensor_checks.cpp
  src/ros/bag_topics.cpp src/ros/ros_bag_output.cpp
  src/export/space_export.cpp
  src/streams/record_loop.cpp src/streams/bag_loop.cpp
  src/streams/fuse_stream.cpp src/streams/log_input.cpp src/streams/convert_stream.cpp
  src/streams/generate_stream.cpp
  src/streams/batch_run.cpp src/streams/batch_entry.cpp
  src/streams/pipeline.cpp)
target_include_directories(contactfuse_io PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(contactfuse_io PUBLIC contactfuse_generators
                                     PRIVATE TBB::tbb nlohmann_json::nlohmann_json simdjson::simdjson yaml-cpp ${OCTOMAP_LIBRARIES}
                                             pcl_common pcl_io zstd xxhash)
add_library(contactfuse_sim STATIC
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
  src/sim/experiment_runner.cpp)
target_link_libraries(contactfuse_sim PUBLIC contactfuse_io PRIVATE TBB::tbb nlohmann_json::nlohmann_json pcl_common pcl_surface)
# PCL's headers (and their Boost and FLANN) only where they are used. /usr/include is left out: as a
# plain -I it would break libstdc++'s #include_next.
set(contactfuse_pcl_includes ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM contactfuse_pcl_includes /usr/include)
set_source_files_properties(src/generators/range_generator.cpp src/io/sensor_log.cpp src/sim/resting_pose.cpp src/util/pcl_console.cpp PROPERTIES INCLUDE_DIRECTORIES "${contactfuse_pcl_includes}"
                            COMPILE_OPTIONS "-Wno-array-bounds")  # GCC 12 false positive inside PCL's Eigen code
# Position-independent, so that libcontactfuse.so below can take what it uses.
foreach(layer contactfuse_core contactfuse_model contactfuse_generators contactfuse_io contactfuse_sim)
  target_include_directories(${layer} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernels ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${layer} PRIVATE $<BUILD_INTERFACE:contactfuse_warnings>)
  set_target_properties(${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  string(REPLACE "contactfuse_" "" name ${layer})
  set_target_properties(${layer} PROPERTIES EXPORT_NAME ${name})
  add_library(contactfuse::${name} ALIAS ${layer})
endforeach()
add_library(contactfuse INTERFACE)
target_link_libraries(contactfuse INTERFACE contactfuse_sim)
add_library(contactfuse::contactfuse ALIAS contactfuse)

# Precompiled headers: Eigen and the standard library are most of what each file parses (7 of a test
# file's 11 s at -O3), and 2 cores parse them once per target instead of once per file. Off with
# -DCONTACTFUSE_PCH=OFF, to check that every file includes what it uses (layout.include_rules does not).
option(CONTACTFUSE_PCH "Precompile the headers most files include" ON)
set(contactfuse_pch_headers <algorithm> <cmath> <cstdint> <filesystem> <fstream> <limits> <map> <memory> <optional>
                            <sstream> <string> <utility> <vector> <Eigen/Core> <Eigen/Geometry>)
if(CONTACTFUSE_PCH)
  target_precompile_headers(contactfuse_core PRIVATE ${contactfuse_pch_headers})
  foreach(layer contactfuse_model contactfuse_generators contactfuse_io contactfuse_sim)
    target_precompile_headers(${layer} REUSE_FROM contactfuse_core)
  endforeach()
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
    contactfuse_optional_missing("no ROS bag support, missing ${contactfuse_ros_missing} (scripts/setup.sh installs librosbag-dev and the message packages)")
  else()
    set(contactfuse_ros_found ON)
  endif()
endif()
if(contactfuse_ros_found)
  add_library(contactfuse_ros STATIC src/ros/ros_bag_io.cpp src/ros/ros_bag_check.cpp)
  set_target_properties(contactfuse_ros PROPERTIES CXX_STANDARD 17)
  target_include_directories(contactfuse_ros SYSTEM PRIVATE ${contactfuse_ros_includes})
  target_link_libraries(contactfuse_ros PRIVATE ${contactfuse_ros_libraries})
  message(STATUS "contactfuse: ROS bag support on")
else()
  add_library(contactfuse_ros STATIC src/ros/ros_bag_unavailable.cpp)
endif()
target_include_directories(contactfuse_ros PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(contactfuse_ros PUBLIC contactfuse_core PRIVATE $<BUILD_INTERFACE:contactfuse_warnings>)
set_target_properties(contactfuse_ros PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ros)
add_library(contactfuse::ros ALIAS contactfuse_ros)
target_link_libraries(contactfuse_io PUBLIC contactfuse_ros)

# The C API (include/contactfuse/contactfuse.h) as libcontactfuse.so: the static library inside, and
# only the cf_* functions exported (src/capi/exports.map), so it can sit beside anything.
# Before 1.0 a minor version may change the ABI (cf_config grew in 0.2 and 0.3), so the soname is MAJOR.MINOR.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(contactfuse_soversion ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(contactfuse_soversion ${PROJECT_VERSION_MAJOR})
endif()
# Two shared libraries carry the C API:
#   libcontactfuse.so           contactfuse.h: fuses clouds and reads fuse logs. Of the core's and the
#                               formats' dependencies it keeps only what those object files use
#                               (--as-needed): no PCL, VTK, Embree or ROS is loaded with it.
#   libcontactfuse_pipeline.so  contactfuse.h and pipeline.h: the same, and the sensor-level Pipeline
#                               (generators, robot models: the whole library).
add_library(contactfuse_capi_objects OBJECT src/capi/contactfuse_c.cpp)
add_library(contactfuse_c SHARED $<TARGET_OBJECTS:contactfuse_capi_objects>)
add_library(contactfuse_pipeline_c SHARED $<TARGET_OBJECTS:contactfuse_capi_objects> src/capi/pipeline_c.cpp)
set_target_properties(contactfuse_c PROPERTIES OUTPUT_NAME contactfuse EXPORT_NAME c)
set_target_properties(contactfuse_pipeline_c PROPERTIES OUTPUT_NAME contactfuse_pipeline EXPORT_NAME c_pipeline)
target_link_libraries(contactfuse_capi_objects PRIVATE contactfuse_io contactfuse_warnings)  # for the include paths
target_link_libraries(contactfuse_c PRIVATE contactfuse_io)
target_link_libraries(contactfuse_pipeline_c PRIVATE contactfuse contactfuse_warnings)
foreach(capi contactfuse_capi_objects contactfuse_c contactfuse_pipeline_c)
  set_target_properties(${capi} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${capi} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
  target_compile_definitions(${capi} PRIVATE CONTACTFUSE_VERSION="${PROJECT_VERSION}")
endforeach()
foreach(capi contactfuse_c contactfuse_pipeline_c)
  set_target_properties(${capi} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${contactfuse_soversion}
                                           LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/capi/exports.map)
  target_link_options(${capi} PRIVATE -Wl,--as-needed -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/capi/exports.map)
  if(NOT CONTACTFUSE_SANITIZE)  # clang's sanitizer runtimes come with the executable, not the library
    target_link_options(${capi} PRIVATE -Wl,--no-undefined)
  endif()
endforeach()
add_library(contactfuse::c ALIAS contactfuse_c)
add_library(contactfuse::c_pipeline ALIAS contactfuse_pipeline_c)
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
# A package of two extension modules: _fusion (the core and the log formats, what `import contactfuse`
# loads) and _run (the `run` verb: the whole library, with PCL and Embree, loaded on first use).
set(contactfuse_python_dir ${CMAKE_CURRENT_BINARY_DIR}/python)  # PYTHONPATH for the tests
if(pybind11_FOUND AND Python3_Development.Module_FOUND)
  pybind11_add_module(contactfuse_python MODULE NO_EXTRAS src/python/fusion_module.cpp)  # no LTO: build time on 2 cores
  target_link_libraries(contactfuse_python PRIVATE contactfuse_io)  # of it, the objects fusion uses
  pybind11_add_module(contactfuse_python_run MODULE NO_EXTRAS src/python/run_module.cpp)
  target_link_libraries(contactfuse_python_run PRIVATE contactfuse)
  foreach(pair "contactfuse_python|_fusion" "contactfuse_python_run|_run")
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 module)
    list(GET pair 1 name)
    set_target_properties(${module} PROPERTIES OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${contactfuse_python_dir}/contactfuse)
    target_include_directories(${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
    target_compile_definitions(${module} PRIVATE CONTACTFUSE_VERSION="${PROJECT_VERSION}")
    install(TARGETS ${module} LIBRARY DESTINATION lib/python3/dist-packages/contactfuse)
  endforeach()
  configure_file(src/python/contactfuse/__init__.py ${contactfuse_python_dir}/contactfuse/__init__.py COPYONLY)
  install(FILES src/python/contactfuse/__init__.py DESTINATION lib/python3/dist-packages/contactfuse)
else()
  contactfuse_optional_missing("no pybind11-dev or python3-dev, so no Python module (scripts/setup.sh installs them)")
endif()

# Install: the layers, the C library, the public headers, the CLI, and a CMake package, so that a
# frontend can find_package(contactfuse COMPONENTS core) and link contactfuse::core (only Eigen and
# TBB are looked for), or take contactfuse::contactfuse (C++, static, everything) or contactfuse::c
# (the C API, libcontactfuse.so). Without COMPONENTS the package is all of them.
include(CMakePackageConfigHelpers)
foreach(layer ${contactfuse_layer_targets})
  string(REPLACE "contactfuse_" "" name ${layer})
  install(TARGETS ${layer} EXPORT contactfuse-${name} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT contactfuse-${name} NAMESPACE contactfuse:: FILE contactfuse-${name}-targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contactfuse)
endforeach()
install(TARGETS contactfuse EXPORT contactfuse-contactfuse)
install(EXPORT contactfuse-contactfuse NAMESPACE contactfuse:: FILE contactfuse-contactfuse-targets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contactfuse)
install(TARGETS contactfuse_c contactfuse_pipeline_c EXPORT contactfuse-c LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT contactfuse-c NAMESPACE contactfuse:: FILE contactfuse-c-targets.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contactfuse)
install(TARGETS contactfuse_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/contactfuse DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES LICENSE CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfigVersion.cmake COMPATIBILITY SameMinorVersion)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/contactfuseConfig.cmake [=[
# find_package(contactfuse [COMPONENTS core model generators ros io sim contactfuse c]); none: all.
# c: contactfuse::c (libcontactfuse.so) and contactfuse::c_pipeline (libcontactfuse_pipeline.so).
# Each component finds only its own dependencies and those of the layers below it.
include(CMakeFindDependencyMacro)
set(_cf_known core model generators ros io sim contactfuse c)
set(_cf_below_model core)
set(_cf_below_generators model)
set(_cf_below_ros core)
set(_cf_below_io generators ros)
set(_cf_below_sim io)
set(_cf_below_contactfuse sim)
set(_cf_wanted ${contactfuse_FIND_COMPONENTS})
if(NOT _cf_wanted)
  set(_cf_wanted contactfuse c)
endif()
set(_cf_closure)
while(_cf_wanted)
  list(POP_FRONT _cf_wanted _cf_c)
  if(NOT _cf_c IN_LIST _cf_known)
    set(contactfuse_FOUND FALSE)
    set(contactfuse_NOT_FOUND_MESSAGE "unknown component '${_cf_c}'; the components are ${_cf_known}")
    return()
  endif()
  if(NOT _cf_c IN_LIST _cf_closure)
    list(APPEND _cf_closure ${_cf_c})
    list(APPEND _cf_wanted ${_cf_below_${_cf_c}})
  endif()
endwhile()
# In layer order, lowest first, so that each targets file finds the layers it links.
foreach(_cf_c IN LISTS _cf_known)
  if(NOT _cf_c IN_LIST _cf_closure)
    continue()
  endif()
  if(_cf_c STREQUAL "core")
    find_dependency(Eigen3 3.4 NO_MODULE)
    find_dependency(TBB)
  elseif(_cf_c STREQUAL "model")
    find_dependency(urdfdom)
    find_dependency(yaml-cpp)
    find_dependency(embree 3)
    find_dependency(tinyobjloader)  # Assimp is linked by name
  elseif(_cf_c STREQUAL "io")
    find_dependency(nlohmann_json 3)
    find_dependency(simdjson)
    find_dependency(octomap)  # zstd, xxhash and PCL's io by name
  elseif(_cf_c STREQUAL "sim")
    find_dependency(nlohmann_json 3)
  endif()
  # PCL (pcl_common, pcl_registration, pcl_io, pcl_surface) and ROS are linked by library name or
  # path, which the linker finds on its own: no find_package(PCL), and so no VTK and MPI.
  include(${CMAKE_CURRENT_LIST_DIR}/contactfuse-${_cf_c}-targets.cmake)
  set(contactfuse_${_cf_c}_FOUND TRUE)
endforeach()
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
# The libraries' coverage counters, which guide libFuzzer into the code under fuzz. On for long fuzzing
# (scripts/fuzz.sh of a minute or more, in build-fuzz-coverage/); off in the sanitized tree the unit
# tests and CI's short fuzzing share (build-fuzz/), so that the tests link libraries without them:
# there each fuzz target is guided by its own code only, and replays its corpus in full.
option(CONTACTFUSE_FUZZ_COVERAGE "with CONTACTFUSE_FUZZ: the libraries carry libFuzzer's coverage counters" ON)
if(CONTACTFUSE_FUZZ AND CONTACTFUSE_FUZZ_COVERAGE)
  foreach(target contactfuse_core contactfuse_model contactfuse_generators contactfuse_io contactfuse_ros
                 contactfuse_sim contactfuse_capi_objects contactfuse_c contactfuse_pipeline_c
                 contactfuse_python contactfuse_python_run)
    if(TARGET ${target})
      target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
  endforeach()
endif()
if(CONTACTFUSE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
