# Every --json FILE|- of the two programs writes one JSON object whose first
# keys are "format" (the name docs/json-output.md gives it) and "version" (1),
# with the keys the documentation lists; '-' writes it to stdout instead of
# the text report.
#   -DPGM=<program> -DANCHORING=<program> -DMODEL=<small .uai> -DCRFD=<CRF dataset> -DDEMO=<data/demo>
#   -DWITH_PCL=ON|OFF
#   -DDIR=<work dir>
cmake_policy(SET CMP0054 NEW)
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})

# The demo recording, with its clouds when the build reads PCD files
# (CA_WITH_PCL) and without them otherwise: RECORDING is its directory.
file(READ ${DEMO}/recording/recording.jsonl demo_text)
if(NOT WITH_PCL)
  string(REGEX REPLACE ", *\"cloud\": *\"[^\"]*\"" "" demo_text "${demo_text}")
endif()
set(RECORDING ${DIR}/demo_recording)
file(MAKE_DIRECTORY ${RECORDING})
file(WRITE ${RECORDING}/recording.jsonl "${demo_text}")
if(WITH_PCL)
  file(CREATE_LINK ${DEMO}/recording/clouds ${RECORDING}/clouds SYMBOLIC)
endif()

function(run program)
  execute_process(COMMAND ${program} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${program} ${ARGN}: exit status ${rc}\n${out}${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

# check_doc(text format key...): `text` is a JSON object starting with
# "format": FORMAT and "version": 1 and holding every key given.
function(check_doc text format)
  string(JSON type ERROR_VARIABLE error TYPE "${text}")
  if(error OR NOT type STREQUAL "OBJECT")
    message(FATAL_ERROR "${format}: not a JSON object (${error}):\n${text}")
  endif()
  # The key order as written (CMake's JSON functions sort the members).
  if(NOT text MATCHES "^{[ \n]*\"format\": *\"${format}\",[ \n]*\"version\": *1,")
    string(SUBSTRING "${text}" 0 120 head)
    message(FATAL_ERROR "${format}: expected \"format\": \"${format}\", \"version\": 1 first, got:\n${head}")
  endif()
  foreach(key ${ARGN})
    string(REPLACE " " ";" path "${key}")  # "rows 0 method": a path into the document
    string(JSON ignored ERROR_VARIABLE error GET "${text}" ${path})
    if(error)
      message(FATAL_ERROR "${format}: no key ${key}: ${error}")
    endif()
  endforeach()
endfunction()

function(check_file file format)
  file(READ ${file} text)
  check_doc("${text}" ${format} ${ARGN})
endfunction()

# pgm infer: to a file, and to stdout next to --out.
run(${PGM} infer ${MODEL} --task MAP --method icm --out ${DIR}/s.MAP --json ${DIR}/infer.json -q)
check_file(${DIR}/infer.json pgm-infer model method task energy lower_bound log_z iterations converged seconds)
run(${PGM} infer ${MODEL} --task MAR --out ${DIR}/s.MAR --json - -q)
check_doc("${out}" pgm-infer log_z)

# pgm compare: the table, or the JSON alone on stdout.
run(${PGM} compare ${MODEL} --json ${DIR}/compare.json)
if(NOT out MATCHES "^model ")
  message(FATAL_ERROR "compare --json FILE: the table is missing on stdout:\n${out}")
endif()
check_file(${DIR}/compare.json pgm-compare model variables factors exact rows)
run(${PGM} compare ${MODEL} --methods icm,lbp --json -)
check_doc("${out}" pgm-compare exact "rows 0 method" "rows 0 energy" "rows 1 mean_tv")
string(JSON rows LENGTH "${out}" rows)
if(NOT rows EQUAL 3)
  message(FATAL_ERROR "compare --methods icm,lbp: expected 3 rows (icm MAP, lbp MAP and MAR), got ${rows}")
endif()

# pgm train, then evaluate, crossval and predict on the CRF fixture.
run(${PGM} train ${CRFD} --out ${DIR}/crf.json --l2 0.1 -q)
run(${PGM} evaluate ${DIR}/crf.json ${CRFD} --methods icm,junction-tree --json ${DIR}/evaluate.json)
check_file(${DIR}/evaluate.json pgm-evaluate model dataset graphs "methods 1 accuracy")
run(${PGM} crossval ${CRFD} --l2 0.1 -q --json -)
check_doc("${out}" pgm-crossval dataset graphs groups methods folds)
# With the strengths selected, each fold's selection and its candidates.
run(${PGM} crossval ${CRFD} --select-rule one-se -q --json -)
check_doc("${out}" pgm-crossval "folds 0 selection rule" "folds 0 selection candidates 0 standard_error"
          "folds 0 selection candidates 0 fold_correct 0" "folds 0 selection candidates 0 fold_total 0"
          "folds 0 selection candidates 0 chosen")
string(JSON rule GET "${out}" folds 0 selection rule)
if(NOT rule STREQUAL "one-se")
  message(FATAL_ERROR "crossval --select-rule one-se: the selection's rule is '${rule}'")
endif()
run(${PGM} crossval ${CRFD} --select-score log-loss -q --json -)
check_doc("${out}" pgm-crossval "folds 0 selection score" "folds 0 selection marginal_solver"
          "folds 0 selection candidates 0 log_loss")
string(JSON marginals GET "${out}" folds 0 selection marginal_solver)
if(NOT marginals STREQUAL "lbp")
  message(FATAL_ERROR "crossval --select-score log-loss: the marginals are '${marginals}', expected lbp (icm has none)")
endif()
run(${PGM} predict ${DIR}/crf.json ${CRFD} --format csv --out ${DIR}/predict.csv --json ${DIR}/predict.json -q)
check_file(${DIR}/predict.json pgm-predict model dataset method "graphs 0 nodes 0 class")
file(STRINGS ${DIR}/predict.csv csv_head LIMIT_COUNT 1)
if(NOT csv_head MATCHES "^graph,")
  message(FATAL_ERROR "predict --format csv --json: the CSV is missing: ${csv_head}")
endif()
run(${PGM} predict ${DIR}/crf.json ${CRFD} -q)
check_doc("${out}" pgm-predict graphs)

# anchoring inspect.
run(${ANCHORING} inspect ${RECORDING} --json ${DIR}/inspect.json -q)
check_file(${DIR}/inspect.json anchoring-inspect recordings "summary frames" "summary tracks" "summary categories")
run(${ANCHORING} inspect ${RECORDING} --json -)
check_doc("${out}" anchoring-inspect "recordings 0 path" "summary detections")

# anchoring run (with a blackboard for the queries below).
run(${ANCHORING} run ${RECORDING} --model ${DEMO}/model.json --out ${DIR}/run --blackboard ${DIR}/bb.db
    --json ${DIR}/run.json -q)
check_file(${DIR}/run.json anchoring-run frames anchors "events track" tracks association pipeline_ms_per_frame
           written)
run(${ANCHORING} run ${RECORDING} --model ${DEMO}/model.json --out ${DIR}/run_stdout --json - -q)
check_doc("${out}" anchoring-run frames)

# anchoring blackboard objects, history, changes.
run(${ANCHORING} blackboard ${DIR}/bb.db objects --json ${DIR}/objects.json)
check_file(${DIR}/objects.json anchoring-blackboard-objects store at objects)
run(${ANCHORING} blackboard ${DIR}/bb.db objects --at 1e9 --json -)
check_doc("${out}" anchoring-blackboard-objects "objects 0 symbol" "objects 0 class" "objects 0 pose x"
          "objects 0 box_size")
string(JSON symbol GET "${out}" objects 0 symbol)
run(${ANCHORING} blackboard ${DIR}/bb.db history ${symbol} --json -)
check_doc("${out}" anchoring-blackboard-history symbol "points 0 start" "points 0 finish" "points 0 state symbol")
run(${ANCHORING} blackboard ${DIR}/bb.db changes --from 0 --to 1e9 --json ${DIR}/changes.json)
check_file(${DIR}/changes.json anchoring-blackboard-changes from to started ended extended "started 0 class")

# anchoring evaluate on two scenes made from the demo recording.
foreach(scene a b)
  file(MAKE_DIRECTORY ${DIR}/ds/${scene})
  string(REGEX REPLACE "\"scene\": *\"[^\"]*\"" "\"scene\": \"demo_${scene}\"" text "${demo_text}")
  file(WRITE ${DIR}/ds/${scene}/recording.jsonl "${text}")
  if(WITH_PCL)
    file(CREATE_LINK ${DEMO}/recording/clouds ${DIR}/ds/${scene}/clouds SYMBOLIC)
  endif()
endforeach()
run(${ANCHORING} evaluate ${DIR}/ds --out ${DIR}/eval --max-evaluations 5 --json - -q)
check_doc("${out}" anchoring-evaluation scenes table7_accuracy folds options command)
# A --json file that is one of the inputs is refused before any work.
file(READ ${DIR}/ds/a/recording.jsonl before)
execute_process(COMMAND ${ANCHORING} evaluate ${DIR}/ds --out ${DIR}/eval2 --json ${DIR}/ds/a/recording.jsonl -q
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
file(READ ${DIR}/ds/a/recording.jsonl after)
if(NOT rc EQUAL 1 OR NOT before STREQUAL after OR NOT err MATCHES "is also an input")
  message(FATAL_ERROR "evaluate --json over a recording: status ${rc}, ${err}")
endif()
file(COPY ${MODEL} DESTINATION ${DIR}/model_copy)
get_filename_component(model_name ${MODEL} NAME)
execute_process(COMMAND ${PGM} infer ${DIR}/model_copy/${model_name} --out ${DIR}/x.MAR
                        --json ${DIR}/model_copy/${model_name}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "is also an input")
  message(FATAL_ERROR "infer --json over the model: status ${rc}, ${err}")
endif()
