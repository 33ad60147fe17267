# Runs `pgm infer` and compares its solution file with a golden file.
#   -DPGM=<program> -DMODEL=<model> -DTASK=<MAR|PR|MAP> -DGOLDEN=<file> -DOUT=<file>
#   [-DEVIDENCE=<file>] [-DMETHOD=<name>]
if(NOT METHOD)
  set(METHOD junction-tree)
endif()
set(extra)
if(EVIDENCE)
  set(extra --evidence ${EVIDENCE})
endif()
file(REMOVE ${OUT})
execute_process(
  COMMAND ${PGM} infer ${MODEL} --task ${TASK} --method ${METHOD} --precision 6 --quiet
          --output ${OUT} ${extra}
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pgm infer failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${GOLDEN} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  file(READ ${OUT} got)
  file(READ ${GOLDEN} want)
  message(FATAL_ERROR "${OUT} differs from ${GOLDEN}\n--- got:\n${got}--- expected:\n${want}")
endif()
