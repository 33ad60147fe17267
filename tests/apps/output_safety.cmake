# Outputs never destroy inputs, links are written through, and names from
# data never become paths.
# -DPGM=program -DANCHORING=program -DFIXTURES=tests/apps/fixtures
# -DCRFD=crf dataset -DDEMO=data/demo -DKTH=KTH fixture dir -DDIR=work dir
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})

# run(expect_ok program args...): runs; checks the exit code.
function(run expect_ok)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(expect_ok AND NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN} failed (${rc}): ${err}")
  endif()
  if(NOT expect_ok AND rc EQUAL 0)
    message(FATAL_ERROR "${ARGN} succeeded, expected a failure")
  endif()
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

# expect_same(a b): the files are byte for byte equal.
function(expect_same a b)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${a} ${b} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${a} was changed (differs from ${b})")
  endif()
endfunction()

function(expect_in text what)
  string(FIND "${text}" "${what}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected '${what}' in: ${text}")
  endif()
endfunction()

# pgm infer M -o M, pgm convert M M: refused, the model untouched.
file(COPY ${FIXTURES}/small.uai DESTINATION ${DIR})
set(model ${DIR}/small.uai)
run(OFF ${PGM} infer ${model} -t MAR -o ${model})
expect_in("${err}" "is also an input")
expect_same(${model} ${FIXTURES}/small.uai)
run(OFF ${PGM} infer ${model} -t MAR -e ${model} -o ${DIR}/../output_safety/small.uai)
expect_same(${model} ${FIXTURES}/small.uai)
run(OFF ${PGM} convert ${model} ${model})
expect_same(${model} ${FIXTURES}/small.uai)

# -o LINK writes the link's target; the link stays a link.
file(WRITE ${DIR}/target.MAR "old")
file(CREATE_LINK target.MAR ${DIR}/link.MAR SYMBOLIC)
run(ON ${PGM} infer ${model} -t MAR -o ${DIR}/link.MAR -q)
if(NOT IS_SYMLINK ${DIR}/link.MAR)
  message(FATAL_ERROR "${DIR}/link.MAR is no longer a symbolic link")
endif()
file(READ ${DIR}/target.MAR written)
expect_in("${written}" "MAR")

# pgm train D -o D: refused, the dataset untouched.
file(COPY ${CRFD} DESTINATION ${DIR})
get_filename_component(crfd_name ${CRFD} NAME)
run(OFF ${PGM} train ${DIR}/${crfd_name} -o ${DIR}/${crfd_name})
expect_same(${DIR}/${crfd_name} ${CRFD})

# anchoring train REC --out REC/recording.jsonl: refused.
file(COPY ${DEMO}/recording DESTINATION ${DIR})
run(OFF ${ANCHORING} train ${DIR}/recording --out ${DIR}/recording/recording.jsonl)
expect_in("${err}" "is also an input")
expect_same(${DIR}/recording/recording.jsonl ${DEMO}/recording/recording.jsonl)

# anchoring run: an output that is the model, a blackboard that is the recording.
file(COPY ${DEMO}/model.json DESTINATION ${DIR}/runout)
file(RENAME ${DIR}/runout/model.json ${DIR}/runout/world.json)
run(OFF ${ANCHORING} run ${DIR}/recording --model ${DIR}/runout/world.json --out ${DIR}/runout)
expect_same(${DIR}/runout/world.json ${DEMO}/model.json)
run(OFF ${ANCHORING} run ${DIR}/recording --model ${DEMO}/model.json --out ${DIR}/run2
    --blackboard ${DIR}/recording/recording.jsonl)
expect_same(${DIR}/recording/recording.jsonl ${DEMO}/recording/recording.jsonl)

# anchoring import-kth DIR --out DIR/x.xml: refused.
file(COPY ${KTH} DESTINATION ${DIR})
get_filename_component(kth_name ${KTH} NAME)
file(GLOB xmls ${DIR}/${kth_name}/*.xml)
list(GET xmls 0 first_xml)
file(COPY ${first_xml} DESTINATION ${DIR}/xml_copy)
get_filename_component(first_name ${first_xml} NAME)
run(OFF ${ANCHORING} import-kth ${DIR}/${kth_name} --out ${first_xml})
expect_same(${first_xml} ${DIR}/xml_copy/${first_name})

# anchoring blackboard S export --yaml --out S: refused, the store untouched.
run(ON ${ANCHORING} blackboard ${DIR}/bb.db import ${LISTING})
file(COPY ${DIR}/bb.db DESTINATION ${DIR}/bb_copy)
run(OFF ${ANCHORING} blackboard ${DIR}/bb.db export --yaml --out ${DIR}/bb.db)
expect_same(${DIR}/bb.db ${DIR}/bb_copy/bb.db)

# A scene name from a recording never becomes a path: evaluate refuses it.
file(MAKE_DIRECTORY ${DIR}/ds/a ${DIR}/ds/b ${DIR}/ds/events)
file(READ ${DEMO}/recording/recording.jsonl text)
string(REGEX REPLACE "\"scene\": *\"[^\"]*\"" "\"scene\": \"../../escaped\"" bad "${text}")
file(WRITE ${DIR}/ds/a/recording.jsonl "${bad}")
file(WRITE ${DIR}/ds/b/recording.jsonl "${text}")
run(OFF ${ANCHORING} evaluate ${DIR}/ds --out ${DIR}/ds/events/out)
expect_in("${err}" "path separator")
if(EXISTS ${DIR}/escaped.jsonl OR EXISTS ${DIR}/ds/escaped.jsonl)
  message(FATAL_ERROR "an event log was written outside the output directory")
endif()
run(OFF ${ANCHORING} inspect ${DIR}/ds/a)
expect_in("${err}" "path separator")

# A temporary left by a killed run (its process gone) is removed by the next
# run into the same directory; the outputs are complete.
file(MAKE_DIRECTORY ${DIR}/run3)
file(WRITE ${DIR}/run3/.events.jsonl.partial-999999999 "half a line")
run(ON ${ANCHORING} run ${DIR}/recording --model ${DEMO}/model.json --out ${DIR}/run3 --progress-every 0)
if(EXISTS ${DIR}/run3/.events.jsonl.partial-999999999)
  message(FATAL_ERROR "the stale temporary of a killed run was left in ${DIR}/run3")
endif()
file(GLOB leftovers ${DIR}/run3/.*partial*)
if(leftovers)
  message(FATAL_ERROR "temporaries left after a run: ${leftovers}")
endif()
if(NOT EXISTS ${DIR}/run3/events.jsonl OR NOT EXISTS ${DIR}/run3/world.json)
  message(FATAL_ERROR "run wrote no events.jsonl / world.json")
endif()
