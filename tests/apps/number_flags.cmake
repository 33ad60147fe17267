# Numeric flags that must be finite (and >= 0 for L2 strengths): nan, inf and
# negative values are usage errors with a one-line message naming the flag and
# a non-zero exit, not a run with the defaults. A set --l2 reaches the model.
# -DPGM=program -DANCHORING=program -DKTH=scene dir -DRECORDINGS=dir -DDIR=work dir
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})

function(expect_rejected program expected)
  execute_process(COMMAND ${program} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}: exit code 0, expected a usage error\n${out}${err}")
  endif()
  if(NOT err MATCHES "${expected}")
    message(FATAL_ERROR "${ARGN}: expected a message matching '${expected}', got: ${err}")
  endif()
endfunction()

execute_process(COMMAND ${ANCHORING} import-kth ${KTH} --out ${DIR}/kth.crfds
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import-kth failed (${rc}): ${err}")
endif()
set(ds ${DIR}/kth.crfds)

expect_rejected(${PGM} "--l2: expected a finite number >= 0, found 'nan'" train ${ds} --out ${DIR}/m.json --l2 nan)
expect_rejected(${PGM} "--l2: expected a finite number >= 0, found '-1'" train ${ds} --out ${DIR}/m.json --l2 -1)
expect_rejected(${PGM} "--l2: expected a finite number >= 0, found 'inf'" crossval ${ds} --l2 inf)
expect_rejected(${PGM} "--l2-node: expected auto or a finite number >= 0, found 'nan'" train ${ds} --out ${DIR}/m.json --l2-node nan)
expect_rejected(${PGM} "--l2-edge: expected auto or a finite number >= 0, found '-0.5'" train ${ds} --out ${DIR}/m.json --l2-edge=-0.5)
if(EXISTS ${DIR}/m.json)
  message(FATAL_ERROR "a rejected run wrote ${DIR}/m.json")
endif()
expect_rejected(${ANCHORING} "--l2-node: expected auto or a finite number >= 0, found 'nan'" train ${RECORDINGS} --out ${DIR}/a.model --l2-node nan)
expect_rejected(${ANCHORING} "--l2-edge: expected auto or a finite number >= 0, found '-1'" train ${RECORDINGS} --out ${DIR}/a.model --l2-edge -1)

# A set --l2 overrides both strengths; without it --l2-node / --l2-edge apply,
# and a strength left at auto is chosen by inner cross-validation.
function(train_l2 model)
  execute_process(COMMAND ${PGM} train ${ds} --out ${model} --quiet --max-evaluations 5 ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pgm train ${ARGN} failed (${rc}): ${err}")
  endif()
  file(READ ${model} json)
  set(json "${json}" PARENT_SCOPE)
endfunction()
train_l2(${DIR}/both.json --l2 0.25 --l2-node 0.5)
if(NOT json MATCHES "\"l2_node\": *0\\.25[,\n ]" OR NOT json MATCHES "\"l2_edge\": *0\\.25[,\n ]")
  message(FATAL_ERROR "--l2 0.25: the model does not record both strengths as 0.25:\n${json}")
endif()
train_l2(${DIR}/node.json --l2-node 0.5 --l2-edge 0.001 --unary-mode confidence_scaled)
if(NOT json MATCHES "\"l2_node\": *0\\.5[,\n ]" OR NOT json MATCHES "\"l2_edge\": *0\\.001[,\n ]")
  message(FATAL_ERROR "--l2-node 0.5 --l2-edge 0.001: unexpected strengths in the model:\n${json}")
endif()
if(json MATCHES "\"selection\"")
  message(FATAL_ERROR "--l2-node 0.5 --l2-edge 0.001 --unary-mode confidence_scaled: a selection is recorded although nothing is left to choose")
endif()
train_l2(${DIR}/auto.json --l2-node 0.5)
if(NOT json MATCHES "\"l2_node\": *0\\.5[,\n ]" OR NOT json MATCHES "\"selection\"")
  message(FATAL_ERROR "--l2-node 0.5 (edge auto): the model records no selection or another node strength:\n${json}")
endif()
