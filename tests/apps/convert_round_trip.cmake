# .uai -> .fg -> .uai with `pgm convert`, then `pgm infer` on the result must
# match the golden marginals of the original.
#   -DPGM=<program> -DMODEL=<model.uai> -DGOLDEN=<MAR file> -DDIR=<scratch dir>
file(MAKE_DIRECTORY ${DIR})
foreach(step "${MODEL};${DIR}/model.fg" "${DIR}/model.fg;${DIR}/back.uai")
  list(GET step 0 in)
  list(GET step 1 out)
  execute_process(COMMAND ${PGM} convert ${in} ${out} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pgm convert ${in} ${out} failed (${rc}): ${err}")
  endif()
endforeach()
execute_process(
  COMMAND ${PGM} infer ${DIR}/model.fg --task MAR --precision 6 --quiet --output ${DIR}/fg.MAR
  RESULT_VARIABLE rc1 ERROR_VARIABLE err1)
execute_process(
  COMMAND ${PGM} infer ${DIR}/back.uai --task MAR --precision 6 --quiet --output ${DIR}/back.MAR
  RESULT_VARIABLE rc2 ERROR_VARIABLE err2)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "pgm infer failed: ${err1} ${err2}")
endif()
foreach(f ${DIR}/fg.MAR ${DIR}/back.MAR)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${f} ${GOLDEN} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${f} differs from ${GOLDEN}")
  endif()
endforeach()
