find_package(GTest REQUIRED)
include(GoogleTest)
# The test programs' own code generation, e.g. -Og: scripts/check.sh and scripts/test.sh (CI) build
# them so, since a test file's time goes to optimising gtest's macros (two thirds of it at -O3), not
# to what it tests: the library they link keeps the build type's flags. Empty: the build type's.
set(CONTACTFUSE_TEST_OPTIMIZATION "" CACHE STRING "compile flag for the test programs' own code, e.g. -Og; empty: the build type's")

add_executable(contactfuse_tests
  kernels/test_morton.cpp
  kernels/test_voxelize.cpp
  kernels/test_reduce_by_slot.cpp
  kernels/test_union_find.cpp
  core/test_hypothesis_space.cpp
  core/test_expiry.cpp
  core/test_condensation.cpp
  core/test_integrator.cpp
  core/test_reference.cpp
  streams/test_record_loop.cpp
  streams/test_pipeline.cpp
  streams/test_fuse_stream.cpp
  io/test_fuse_record_parser.cpp
  io/test_fuse_log_reader.cpp
  io/test_cfl.cpp
  ros/test_bag_topics.cpp
  util/test_atomic_file.cpp
  kernels/test_spheres.cpp
  model/test_robot_model.cpp
  model/test_scene.cpp
  model/test_shipped_models.cpp
  generators/test_force_torque_generator.cpp
  generators/test_wrench_conditioning.cpp
  generators/test_tactile_generator.cpp
  generators/test_surface_generators.cpp
  generators/test_simulator_generator.cpp
  generators/test_pose_refinement.cpp
  generators/test_range_generator.cpp
  generators/test_point_clusters.cpp
  generators/test_serial_kdtree.cpp
  io/test_sensor_log.cpp
  io/test_run_config.cpp
  export/test_space_export.cpp
  sim/test_inverse_kinematics.cpp
  sim/test_contact_truth.cpp
  sim/test_noise.cpp
  sim/test_force_torque_model.cpp
  sim/test_tactile_model.cpp
  sim/test_depth_camera_model.cpp
  sim/test_experiment_metrics.cpp
  sim/test_touch_planner.cpp
  sim/test_experiment_runner.cpp
  sim/test_resting_pose.cpp
  core/test_configs.cpp
  streams/test_generate_stream.cpp
  streams/test_batch_run.cpp
  generators/test_surface_sampler.cpp
  generators/test_generator_registry.cpp
  core/test_fusion_rules.cpp
  core/test_contact_tracker.cpp
  core/test_morton_grid.cpp
  core/test_enum_table.cpp
)
target_include_directories(contactfuse_tests PRIVATE ${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(contactfuse_tests PRIVATE contactfuse TBB::tbb nlohmann_json::nlohmann_json GTest::gtest_main ${OCTOMAP_LIBRARIES}
                                                pcl_search pcl_kdtree  # SerialKdTree against PCL's tree
                                                contactfuse_warnings)
target_compile_definitions(contactfuse_tests PRIVATE CONTACTFUSE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
if(contactfuse_ros_found)
  target_sources(contactfuse_tests PRIVATE ros/test_ros_bag_reader.cpp)
endif()
gtest_discover_tests(contactfuse_tests DISCOVERY_TIMEOUT 60)
if(CONTACTFUSE_TEST_OPTIMIZATION)
  target_compile_options(contactfuse_tests PRIVATE ${CONTACTFUSE_TEST_OPTIMIZATION})
endif()
if(CONTACTFUSE_PCH)  # see CMakeLists.txt
  target_precompile_headers(contactfuse_tests PRIVATE ${contactfuse_pch_headers} <gtest/gtest.h> <nlohmann/json.hpp> <random>)
endif()

# ThreadSanitizer (-DCONTACTFUSE_SANITIZE=thread, scripts/tsan.sh): the kernels and the core compiled
# again with their parallel loops on std::threads (kernels/parallel.hpp), which TSan sees, and their
# tests. Debian's TBB is not instrumented, so the rest of the suite cannot be checked this way.
if(CONTACTFUSE_SANITIZE MATCHES "thread")
  find_package(Threads REQUIRED)
  add_executable(contactfuse_tsan_tests
    ${PROJECT_SOURCE_DIR}/kernels/grid/voxelize.cpp ${PROJECT_SOURCE_DIR}/kernels/grid/reduce_by_slot.cpp
    ${PROJECT_SOURCE_DIR}/kernels/fusion/union_find.cpp ${PROJECT_SOURCE_DIR}/kernels/geometry/spheres.cpp
    ${PROJECT_SOURCE_DIR}/src/core/morton_grid.cpp ${PROJECT_SOURCE_DIR}/src/core/hypothesis_space.cpp
    ${PROJECT_SOURCE_DIR}/src/core/expiry_queue.cpp ${PROJECT_SOURCE_DIR}/src/core/cloud_validation.cpp
    ${PROJECT_SOURCE_DIR}/src/core/condensation.cpp ${PROJECT_SOURCE_DIR}/src/core/contact_tracker.cpp
    ${PROJECT_SOURCE_DIR}/src/core/integrator.cpp ${PROJECT_SOURCE_DIR}/src/core/types.cpp
    kernels/test_morton.cpp kernels/test_voxelize.cpp kernels/test_reduce_by_slot.cpp kernels/test_union_find.cpp
    kernels/test_spheres.cpp
    core/test_hypothesis_space.cpp core/test_expiry.cpp core/test_condensation.cpp core/test_integrator.cpp
    core/test_fusion_rules.cpp core/test_contact_tracker.cpp core/test_morton_grid.cpp)
  target_compile_definitions(contactfuse_tsan_tests PRIVATE CONTACTFUSE_STD_THREAD_BACKEND)
  target_include_directories(contactfuse_tsan_tests PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/kernels
                                                            ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(contactfuse_tsan_tests PRIVATE Eigen3::Eigen TBB::tbb GTest::gtest_main Threads::Threads)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/kernels/geometry/spheres.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
  gtest_discover_tests(contactfuse_tsan_tests TEST_PREFIX tsan. DISCOVERY_TIMEOUT 60)
endif()

# The CLI as a user runs it: shipped sample, help, and the exit statuses of the error paths.
add_test(NAME cli.fuse_sample
         COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:contactfuse_cli> -DDATA=${PROJECT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_checks.cmake)
set_tests_properties(cli.fuse_sample PROPERTIES COST 35)  # one of the longest: started first (cli.memory_limits)

# The shipped sample sensor logs are what their simulator writes today.
add_test(NAME data.sample_logs_are_current
         COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:make_sensor_logs> -DDATA=${PROJECT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sample_logs -P ${CMAKE_CURRENT_SOURCE_DIR}/sample_logs_check.cmake)

# Cross-checks of the benchmark baselines (they live in bench/, with OctoMap and PCL).
if(CONTACTFUSE_BUILD_BENCH)
  add_executable(contactfuse_baseline_tests baselines/test_baselines.cpp)
  target_include_directories(contactfuse_baseline_tests PRIVATE ${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(contactfuse_baseline_tests PRIVATE contactfuse contactfuse_baselines TBB::tbb GTest::gtest_main
                                                           contactfuse_warnings)
  gtest_discover_tests(contactfuse_baseline_tests DISCOVERY_TIMEOUT 60)
endif()

# convert and .cfl logs through every verb: round trips, the same frames, damage located (exit 1).
# ROS bags written by python3-rosbag (Debian), when contactfuse has ROS support and the module is there.
if(contactfuse_ros_found AND Python3_EXECUTABLE)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import rosbag, sensor_msgs.msg, geometry_msgs.msg, std_msgs.msg"
                  RESULT_VARIABLE contactfuse_python_rosbag ERROR_QUIET OUTPUT_QUIET)
  if(contactfuse_python_rosbag EQUAL 0)
    add_test(NAME cli.ros_bags COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/rosbag_check.py $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
  else()
    contactfuse_optional_missing("python3-rosbag not found, so no cli.ros_bags test (scripts/setup.sh installs it)")
  endif()
endif()
add_test(NAME cli.batch_interrupted COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_batch_interrupt.sh $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
add_test(NAME cli.batch_killed_and_resumed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_batch_resume.sh $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
# slow: 20 kills take about 12 s; the quick check has BatchRun's resume tests, CI runs this one.
set_tests_properties(cli.batch_killed_and_resumed PROPERTIES TIMEOUT 120 LABELS slow)
# Faults of the machine (a full tmpfs, a folder made read-only, EIO and a growing log injected into
# read(2) by a preloaded library). Not under the sanitizers: ASan must be the first library loaded.
if(NOT CONTACTFUSE_SANITIZE)
  add_library(contactfuse_fault_injection MODULE faults/fault_injection.c)
  target_link_libraries(contactfuse_fault_injection PRIVATE ${CMAKE_DL_LIBS})
  add_test(NAME cli.machine_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_machine_faults.sh
           $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data $<TARGET_FILE:contactfuse_fault_injection>)
  set_tests_properties(cli.machine_faults PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
add_test(NAME cli.convert_and_cfl_logs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_convert.sh $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli.convert_and_cfl_logs PROPERTIES TIMEOUT 120)

add_test(NAME cli.fuse_streams_from_a_pipe COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_streaming.sh $<TARGET_FILE:contactfuse_cli>)
set_tests_properties(cli.fuse_streams_from_a_pipe PROPERTIES TIMEOUT 30)

# An output that is one of the files a verb reads (through a symlink, a hard link or standard input
# too) is refused and the file left whole, in every verb.
add_test(NAME cli.output_that_is_an_input_is_refused
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_output_is_input.sh $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli.output_that_is_an_input_is_refused PROPERTIES TIMEOUT 60)

# The fuse contract checked end to end against an independent Python reference written from
# docs/formats.md, on random logs the C++ tests never see.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  contactfuse_optional_missing("no python3, so no layout, hostile-input, contract and memory tests")
endif()
if(Python3_Interpreter_FOUND)
  set(contactfuse_module_dir "")
  if(TARGET contactfuse_python)
    set(contactfuse_module_dir ${contactfuse_python_dir})
  endif()
  add_test(NAME cli.memory_limits COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/memory_limits.py $<TARGET_FILE:contactfuse_cli>
                                          ${PROJECT_SOURCE_DIR}/data ${contactfuse_module_dir})
  # Each peak is of its own child process (getrusage), so other tests may run beside it.
  # COST: the longest tests start first, so that `ctest -j2` on a fresh build (no timing history)
  # does not leave one running alone at the end.
  set_tests_properties(cli.memory_limits PROPERTIES TIMEOUT 900 LABELS slow COST 80)  # scripts/check.sh leaves it out
  add_test(NAME cli.hostile_inputs COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_inputs.py $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data)
  # The include rules of docs/architecture.md: each component includes only the ones below it.
  add_test(NAME layout.include_rules COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layout_check.py ${PROJECT_SOURCE_DIR})
  add_test(NAME cli.contract_vs_python_reference
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/contract_check.py $<TARGET_FILE:contactfuse_cli> 40)
endif()

# Memory over a long run (scripts/soak.py at test size; --full by hand): needs the benchmarks' soak tool.
if(TARGET contactfuse_soak_stream)
  add_test(NAME soak.memory_is_flat COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/soak.py ${PROJECT_BINARY_DIR})
  set_tests_properties(soak.memory_is_flat PROPERTIES TIMEOUT 300)
endif()

# scripts/slurm/ on a real single-node Slurm that the test starts (skipped without slurm-wlm or root).
add_test(NAME slurm.sharded_batch_matches_one_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_batch.sh $<TARGET_FILE:contactfuse_cli> ${PROJECT_SOURCE_DIR}/data
                 ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(slurm.sharded_batch_matches_one_run PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)

# The installed package works for a frontend: find_package(contactfuse), link, run.
add_test(NAME install.consumer_builds_against_package
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/install_check -DPYTHON=${Python3_EXECUTABLE}
                 -DEXAMPLES=${PROJECT_SOURCE_DIR}/examples -DDATA=${PROJECT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(install.consumer_builds_against_package PROPERTIES TIMEOUT 300 LABELS slow COST 30)  # configures and builds a consumer

# Steady-state fusion allocates nothing per cloud (its own binary: it replaces the global operator new).
add_executable(contactfuse_alloc_tests alloc/test_steady_state_allocations.cpp)
target_link_libraries(contactfuse_alloc_tests PRIVATE contactfuse TBB::tbb GTest::gtest_main contactfuse_warnings)
gtest_discover_tests(contactfuse_alloc_tests DISCOVERY_TIMEOUT 60)

# The C API: unit tests through the shared library alone, and a C99 program that reproduces `fuse`,
# compared byte for byte with the CLI on the shipped sample.
add_executable(contactfuse_capi_tests capi/test_capi.cpp)
target_link_libraries(contactfuse_capi_tests PRIVATE contactfuse_c GTest::gtest_main contactfuse_warnings)
gtest_discover_tests(contactfuse_capi_tests DISCOVERY_TIMEOUT 60)
# The sensor-level C API through libcontactfuse_pipeline.so, against the C++ run job beside it.
add_executable(contactfuse_capi_pipeline_tests capi/test_capi_pipeline.cpp)
target_link_libraries(contactfuse_capi_pipeline_tests PRIVATE contactfuse_pipeline_c contactfuse nlohmann_json::nlohmann_json
                                                              GTest::gtest_main contactfuse_warnings)
target_compile_definitions(contactfuse_capi_pipeline_tests PRIVATE CONTACTFUSE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(contactfuse_capi_pipeline_tests DISCOVERY_TIMEOUT 60)
if(CONTACTFUSE_TEST_OPTIMIZATION)
  target_compile_options(contactfuse_capi_pipeline_tests PRIVATE ${CONTACTFUSE_TEST_OPTIMIZATION})
endif()
add_executable(capi_fuse_log capi/fuse_log.c)
set_target_properties(capi_fuse_log PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(capi_fuse_log PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(capi_fuse_log PRIVATE contactfuse_c)
if(CONTACTFUSE_SANITIZE)  # the library's C++ sanitizer runtime (UBSan's C++ checks) comes with a C++ link
  set_target_properties(capi_fuse_log PROPERTIES LINKER_LANGUAGE CXX)
endif()
add_test(NAME capi.c_example_matches_the_cli
         COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:capi_fuse_log> -DCLI=$<TARGET_FILE:contactfuse_cli>
                 -DLOG=${PROJECT_SOURCE_DIR}/data/sample_fuse.jsonl -DOUT=${CMAKE_CURRENT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/capi/capi_matches_cli.cmake)
# Only the C API leaves the shared library.
add_test(NAME capi.exports_only_the_c_api COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/capi/exports_check.sh $<TARGET_FILE:contactfuse_c>)
add_test(NAME capi.pipeline_library_exports_only_the_c_api
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/capi/exports_check.sh $<TARGET_FILE:contactfuse_pipeline_c> cf_pipeline_create cf_pipeline_step)
add_test(NAME capi.loads_no_sensor_side_libraries COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/capi/loaded_libraries_check.sh $<TARGET_FILE:contactfuse_c>)

# The Python module: pytest against the CLI (skipped when the module is not built).
if(TARGET contactfuse_python)
  add_test(NAME python.module_matches_the_cli COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module_matches_the_cli PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${contactfuse_python_dir};CF_CLI=$<TARGET_FILE:contactfuse_cli>;CF_DATA=${PROJECT_SOURCE_DIR}/data")
endif()
