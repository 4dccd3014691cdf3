# Installs the build into a scratch prefix and builds and runs consumers against it, as frontends
# would: tests/consumer (everything: contactfuse::contactfuse, and the C API through contactfuse::c),
# then tests/consumer/layers once per layer (find_package(contactfuse COMPONENTS <layer>)). The core
# consumer must load nothing but TBB and the C and C++ runtimes.
# Inputs: -DBUILD=build dir -DSOURCE=tests/consumer -DOUT=scratch dir [-DPYTHON=interpreter]
#         [-DEXAMPLES=examples -DDATA=data]
file(REMOVE_RECURSE ${OUT}/prefix ${OUT}/consumer ${OUT}/layers)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${OUT}/prefix RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()

# Configures, builds and runs the consumer in SOURCE_DIR (in BINARY_DIR), with extra -D arguments.
function(build_and_run source_dir binary_dir)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${source_dir} -B ${binary_dir} -DCMAKE_PREFIX_PATH=${OUT}/prefix ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "configuring ${source_dir} ${ARGN} failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${binary_dir} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "building ${source_dir} ${ARGN} failed:\n${out}\n${err}")
  endif()
endfunction()

function(run program)
  execute_process(COMMAND ${program} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "${program} failed (${rc}): ${out}${err}")
  endif()
  message(STATUS "${out}")
endfunction()

build_and_run(${SOURCE} ${OUT}/consumer)
run(${OUT}/consumer/consumer)
run(${OUT}/consumer/consumer_c)
if(DATA)
  run("${OUT}/consumer/consumer_c_pipeline;${DATA}/robot")
endif()

# The installed Python package, when the build has it: fusion from the prefix's dist-packages.
if(PYTHON AND EXISTS ${OUT}/prefix/lib/python3/dist-packages/contactfuse/__init__.py)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${OUT}/prefix/lib/python3/dist-packages ${PYTHON} -c
                          "import contactfuse as cf; f = cf.Integrator(threads=1); f.declare_sources(['t']); fr = f.add_cloud('t', 0.1, [[0.1, 0.2, 0.3]], 0.9); assert fr and len(fr.contacts) == 1; print('python', cf.__version__, cf.__file__)"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "the installed Python package failed: ${out}${err}")
  endif()
  message(STATUS "${out}")
endif()

foreach(layer core model generators io sim)
  build_and_run(${SOURCE}/layers ${OUT}/layers/${layer} -DCOMPONENT=${layer})
  run(${OUT}/layers/${layer}/layer_consumer)
endforeach()

# A generator from outside the library (examples/palm_band_generator) joins the run job through the
# registry: its source is in the frames, the built-ins' are as without it.
if(EXAMPLES AND DATA)
  build_and_run(${EXAMPLES}/palm_band_generator ${OUT}/palm_band)
  execute_process(COMMAND ${OUT}/palm_band/palm_band ${DATA}/robot ${DATA}/logs/force_touch.jsonl
                          ${EXAMPLES}/palm_band_generator/run.yml
                  RESULT_VARIABLE rc OUTPUT_VARIABLE frames ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "the palm_band example failed (${rc}): ${err}")
  endif()
  if(NOT frames MATCHES "\"palm_band\"" OR NOT frames MATCHES "\"force_torque\"")
    message(FATAL_ERROR "the palm_band example's frames name no palm_band or force_torque contact:\n${frames}")
  endif()
  message(STATUS "${err}")
endif()

# The core alone: the shared libraries the program needs, as the loader resolves them.
execute_process(COMMAND ldd ${OUT}/layers/core/layer_consumer RESULT_VARIABLE rc OUTPUT_VARIABLE loaded)
if(rc)
  message(FATAL_ERROR "ldd failed on the core consumer")
endif()
string(REPLACE "\n" ";" lines "${loaded}")
set(names)
foreach(line IN LISTS lines)
  string(STRIP "${line}" line)
  string(REGEX REPLACE "[ \t].*" "" name "${line}")  # the name the program asks for, before "=>"
  get_filename_component(name "${name}" NAME)
  if(name STREQUAL "" OR name MATCHES "^(linux-vdso|ld-linux)")
    continue()
  endif()
  list(APPEND names ${name})
  if(NOT name MATCHES "^lib(tbb|stdc\\+\\+|m|gcc_s|c)\\.so")
    message(FATAL_ERROR "the core consumer loads ${name}; the core needs only TBB (and Eigen, headers):\n${loaded}")
  endif()
endforeach()
if(NOT names MATCHES "libtbb")
  message(FATAL_ERROR "the core consumer does not load TBB: did ldd run on it?\n${loaded}")
endif()
message(STATUS "the core consumer loads only: ${names}")
