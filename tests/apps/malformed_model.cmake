# `pgm infer` on a malformed model: non-zero exit, exactly one line on stderr
# naming the file and line, and an existing --output file left intact.
#   -DPGM=<program> -DMODEL=<bad model> -DLINE=<expected line> -DOUT=<file>
set(prior "prior contents\n")
file(WRITE ${OUT} "${prior}")
execute_process(COMMAND ${PGM} infer ${MODEL} --task MAR --output ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "pgm infer accepted the malformed model ${MODEL}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines lines)
if(NOT lines EQUAL 1)
  message(FATAL_ERROR "expected one line on stderr, got ${lines}: ${err}")
endif()
get_filename_component(name ${MODEL} NAME)
if(NOT err MATCHES "^pgm: .*${name}:${LINE}: ")
  message(FATAL_ERROR "stderr does not name ${name}:${LINE}: ${err}")
endif()
file(READ ${OUT} after)
if(NOT after STREQUAL prior)
  message(FATAL_ERROR "the prior --output file was changed: ${after}")
endif()
