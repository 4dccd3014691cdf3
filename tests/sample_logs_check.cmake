# Regenerates the sample sensor logs into OUT and compares them with the shipped data/logs/.
# Inputs: -DTOOL=make_sensor_logs -DDATA=data dir -DOUT=scratch dir
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${TOOL} ${DATA} ${OUT} RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "make_sensor_logs failed (${status}): ${err}")
endif()
file(GLOB written RELATIVE ${OUT} ${OUT}/*)
list(LENGTH written n)
if(n LESS 7)
  message(FATAL_ERROR "make_sensor_logs wrote only ${written}")
endif()
foreach(f ${written})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/${f} ${DATA}/logs/${f} RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "data/logs/${f} is not what make_sensor_logs writes now: regenerate with\n"
                        "  build/make_sensor_logs data data/logs")
  endif()
endforeach()
