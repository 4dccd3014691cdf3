# Benchmarks: contactfuse's kernels and components against the seed's OctoMap-and-list design and PCL's
# Euclidean clustering, on the same inputs in one binary.
find_package(benchmark REQUIRED)
find_package(absl CONFIG REQUIRED)  # absl::flat_hash_map, a baseline of the fusion kernel (bench only)
# MPI and PCL are found at the top level (the library uses PCL's ICP).

# The baselines: the only place OctoMap and PCL headers are included.
add_library(contactfuse_baselines STATIC baselines/seed_octree_baseline.cpp baselines/pcl_cluster_baseline.cpp)
target_include_directories(contactfuse_baselines PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(contactfuse_baselines PRIVATE ${OCTOMAP_LIBRARIES} pcl_common pcl_search pcl_kdtree
                                                    pcl_segmentation Eigen3::Eigen)

add_executable(contactfuse_bench bench_fusion.cpp bench_condensation.cpp bench_stream.cpp bench_spheres.cpp bench_scene.cpp bench_generators.cpp bench_run.cpp bench_batch.cpp bench_latency.cpp bench_logs.cpp bench_hostile.cpp bench_pipeline.cpp)
target_include_directories(contactfuse_bench PRIVATE ${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(contactfuse_bench PRIVATE contactfuse contactfuse_baselines TBB::tbb benchmark::benchmark_main absl::flat_hash_map
                                                contactfuse_warnings)
target_compile_definitions(contactfuse_bench PRIVATE CONTACTFUSE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                  CONTACTFUSE_CLI="$<TARGET_FILE:contactfuse_cli>")
add_dependencies(contactfuse_bench contactfuse_cli)  # the latency benchmark runs the CLI

# The soak's in-process stream (scripts/soak.py; CTest soak.memory_is_flat at test size).
add_executable(contactfuse_soak_stream soak_stream.cpp)
target_include_directories(contactfuse_soak_stream PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/kernels ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(contactfuse_soak_stream PRIVATE contactfuse_io contactfuse_warnings)
