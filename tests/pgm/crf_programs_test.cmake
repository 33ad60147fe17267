# End-to-end test of `pgm train`, `pgm evaluate` and `pgm crossval` on the
# tiny fixture, and of their one-line errors on bad files.
# Variables: PGM (the program), FIXTURES (tests/pgm/fixtures), WORK (a scratch directory).

include(${CMAKE_CURRENT_LIST_DIR}/program_test_helpers.cmake)

set(data ${FIXTURES}/crf_tiny.crfd)
set(model ${WORK}/crf_programs_tiny.json)
file(REMOVE ${model})

# The defaults: the unary mode and the strengths chosen by inner
# cross-validation (here the log-confidence features, 3 x 3 more weights,
# without edges).
run(TRUE ${PGM} train ${data} --out ${model} --ties full --bias-tie full --no-node-bias)
expect_contains("${out}" "33 weights, 6 graphs, l2_node 1, l2_edge no edges")
expect_contains("${out}" "selection (")
expect_contains("${out}" "* confidence_features:full/full l2_node 1        l2_edge no edges")
run(TRUE ${PGM} train ${data} --out ${model} --ties full --bias-tie full --no-node-bias --unary-mode confidence_scaled)
expect_contains("${out}" "24 weights, 6 graphs")
expect_contains("${err}" "objective")
if(NOT EXISTS ${model})
  message(FATAL_ERROR "pgm train wrote no model")
endif()
file(READ ${model} model_text)
expect_contains("${model_text}" "\"format\": \"pgm-crf-model\"")

run(TRUE ${PGM} evaluate ${model} ${data} --method icm)
expect_contains("${out}" "node type object: accuracy 1.0000 (18 / 18)")

run(TRUE ${PGM} crossval ${data} --edge-bias --quiet)
expect_contains("${out}" "kitchen")
expect_contains("${out}" "total over all folds")

run(TRUE ${PGM} crossval ${data} --unary-only --no-node-bias --quiet)
expect_contains("${out}" "6 weights")

file(WRITE ${WORK}/crf_programs_bad.crfd "pgm-crf-dataset 1\nnode_type o classes a b features x\ngraph g\nnode o a 1 2\n")
run(FALSE ${PGM} train ${WORK}/crf_programs_bad.crfd --out ${WORK}/never.json)
expect_contains("${err}" "crf_programs_bad.crfd:4: node has 2 features")
if(EXISTS ${WORK}/never.json)
  message(FATAL_ERROR "a failed training left a model file")
endif()

file(WRITE ${WORK}/crf_programs_bad.json "{\"format\": \"pgm-crf-model\", \"version\": 1}")
run(FALSE ${PGM} evaluate ${WORK}/crf_programs_bad.json ${data})
expect_contains("${err}" "node_types: missing")

run(FALSE ${PGM} evaluate ${model} ${data} --method no-such-method)
expect_contains("${err}" "pgm: ")

# Several methods in one cross-validation, with the folds and each fold's
# chosen strengths as JSON.
file(REMOVE ${WORK}/crf_programs_cv.json)
run(TRUE ${PGM} crossval ${data} --methods icm,junction-tree --quiet --json ${WORK}/crf_programs_cv.json)
expect_contains("${out}" "junction-tree")
file(READ ${WORK}/crf_programs_cv.json cv_json)
expect_contains("${cv_json}" "\"folds\"")
expect_contains("${cv_json}" "\"selection\"")
expect_contains("${cv_json}" "\"method\": \"junction-tree\"")
expect_contains("${cv_json}" "\"test_group\": \"kitchen\"")

# Training needs every node labelled.
file(WRITE ${WORK}/crf_programs_unlabelled.crfd
     "pgm-crf-dataset 1\nnode_type o classes a b features x\ngraph g\nnode o a 1\ngraph h\nnode o ? 2\n")
run(FALSE ${PGM} train ${WORK}/crf_programs_unlabelled.crfd --out ${WORK}/never.json --l2 0.1)
expect_contains("${err}" "has no class ('?')")
