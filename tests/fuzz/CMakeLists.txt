# libFuzzer targets, one per parser and loader (docs/reliability: RELIABILITY.md). Built with
# -DCONTACTFUSE_FUZZ=ON by clang (Debian's clang and libfuzzer-14-dev), in a build folder of its own;
# scripts/fuzz.sh configures it with ASan + UBSan, builds, and runs each target for a bounded time on
# a copy of its seed corpus (tests/fuzz/corpus/<target>/).
set(contactfuse_fuzz_targets fuse_record sensor_record pcd cfl urdf yaml c_api pipeline)
if(contactfuse_ros_found)
  list(APPEND contactfuse_fuzz_targets ros_bag)
endif()
foreach(target ${contactfuse_fuzz_targets})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
  target_compile_definitions(fuzz_${target} PRIVATE CONTACTFUSE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  if(target STREQUAL "c_api")
    target_link_libraries(fuzz_${target} PRIVATE contactfuse_c)
  elseif(target STREQUAL "pipeline")
    target_link_libraries(fuzz_${target} PRIVATE contactfuse_pipeline_c)
  else()
    target_link_libraries(fuzz_${target} PRIVATE contactfuse TBB::tbb)
  endif()
endforeach()

# Every target's seed corpus replayed once as a test (label `fuzz`): the regression inputs among the
# seeds fail it. ctest -L fuzz in this folder; scripts/fuzz.sh replays them too, then fuzzes.
# The sanitizers' options of scripts/configure_sanitized.sh; ARGN: more variables (NAME=VALUE).
function(contactfuse_fuzz_corpus_test target)
  add_test(NAME fuzz.${target}.corpus_replays_clean
           COMMAND fuzz_${target} -runs=0 -timeout=10 -rss_limit_mb=2048 ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${target})
  set_tests_properties(
    fuzz.${target}.corpus_replays_clean
    PROPERTIES LABELS fuzz TIMEOUT 300
               ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/fuzz/lsan.supp:print_suppressions=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1;${ARGN}")
endfunction()
foreach(target ${contactfuse_fuzz_targets})
  contactfuse_fuzz_corpus_test(${target})
endforeach()

# The Python module's add_cloud, through an embedded interpreter that imports the module built here.
if(TARGET contactfuse_python)
  find_package(Python3 COMPONENTS Development.Embed)
  if(Python3_Development.Embed_FOUND)
    add_executable(fuzz_python fuzz_python.cpp)
    add_dependencies(fuzz_python contactfuse_python)
    target_compile_definitions(fuzz_python PRIVATE CONTACTFUSE_PY_MODULE_DIR="${contactfuse_python_dir}")
    target_compile_options(fuzz_python PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_python PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_python PRIVATE pybind11::headers Python3::Python)
    # LeakSanitizer cannot follow the embedded interpreter's objects (scripts/fuzz.sh).
    contactfuse_fuzz_corpus_test(python ASAN_OPTIONS=detect_leaks=0)
  else()
    contactfuse_optional_missing("no embeddable Python (python3-dev), so no fuzz_python")
  endif()
else()
  contactfuse_optional_missing("no Python package, so no fuzz_python")
endif()
