# What `pgm infer` and `pgm compare` report: exit codes, the lower bound and
# the gap, truncated terms, and the run summary written by `pgm infer --json`.
#   -DPGM=<program> -DFIXTURES=<tests/apps/fixtures> -DDEMO_MODEL=<potts_4x4.uai> -DDIR=<work dir>
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
include(${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake)

# json_get(var file key): the value of a top-level key of a JSON file
# (CMake gives an empty string for null and ON / OFF for true / false).
function(json_get var file key)
  file(READ ${file} doc)
  string(JSON value ERROR_VARIABLE error GET "${doc}" ${key})
  if(error)
    message(FATAL_ERROR "${file}: ${error}\n${doc}")
  endif()
  set(${var} "${value}" PARENT_SCOPE)
endfunction()

set(frustrated ${FIXTURES}/frustrated.uai)

# compare: exact rows, TRW-S's bound and gap, graph cut refusing a
# non-submodular model, the truncated terms of the move makers.
run(${PGM} 0 compare ${DEMO_MODEL})
expect_match("${out}" "junction-tree +MAR( +-)+ +27\\.5356")
expect_match("${out}" "trw-s +MAP +-21\\.318633 +0\\.00e\\+00 +-21\\.318633 +[0-9.e+-]+ +0 ")
run(${PGM} 0 compare ${frustrated} --methods junction-tree,trw-s,graph-cut,alpha-expansion)
expect_match("${out}" "MAP energy -8\\.119696")
expect_match("${out}" "graph-cut +MAP +skipped: graph-cut: the pairwise term of edge 0 \\(variables 0, 1\\) is not submodular")
expect_match("${out}" "alpha-expansion +MAP +-5\\.598422 +2\\.52e\\+00 +- +- +2 ")
expect_match("${out}" "trw-s +MAP +[0-9.-]+ +[0-9.e+-]+ +-9\\.767")

# infer: graph cut refuses by default and names the edge.
run(${PGM} 1 infer ${frustrated} -t MAP -m graph-cut -o ${DIR}/gc.MAP)
expect_match("${err}" "^pgm: graph-cut: the pairwise term of edge 0 \\(variables 0, 1\\) is not submodular")

# infer --json with truncation: counted, neither converged nor bounded.
run(${PGM} 0 infer ${frustrated} -t MAP -m graph-cut -p non_submodular=truncate -o ${DIR}/gc.MAP --json ${DIR}/gc.json)
expect_match("${err}" "not converged, 4 non-submodular terms truncated")
json_get(method ${DIR}/gc.json method)
json_get(task ${DIR}/gc.json task)
json_get(truncated ${DIR}/gc.json truncated_terms)
json_get(converged ${DIR}/gc.json converged)
json_get(bound ${DIR}/gc.json lower_bound)
if(NOT method STREQUAL "graph-cut" OR NOT task STREQUAL "MAP" OR NOT truncated EQUAL 4 OR converged
   OR NOT bound STREQUAL "")
  file(READ ${DIR}/gc.json doc)
  message(FATAL_ERROR "unexpected summary of a truncated cut:\n${doc}")
endif()

# infer --json with TRW-S: the bound, the gap and the energy agree.
run(${PGM} 0 infer ${frustrated} -t MAP -m trw-s -o ${DIR}/trws.MAP --json ${DIR}/trws.json)
expect_match("${err}" "lower bound -9\\.767[0-9]+ \\(gap 3\\.545[0-9]+\\)")
json_get(energy ${DIR}/trws.json energy)
json_get(bound ${DIR}/trws.json lower_bound)
json_get(gap ${DIR}/trws.json gap)
json_get(iterations ${DIR}/trws.json iterations)
json_get(seconds ${DIR}/trws.json seconds)
json_get(logz ${DIR}/trws.json log_z)
expect_match("${energy}" "^-6\\.2225")
expect_match("${bound}" "^-9\\.7676")
expect_match("${gap}" "^3\\.545")
expect_match("${iterations}" "^[1-9][0-9]*$")
expect_match("${seconds}" "^[0-9]")
expect_match("${logz}" "^$")

# infer --json for marginals: log Z, no energy; '-' needs --out (a usage error otherwise).
run(${PGM} 0 infer ${DEMO_MODEL} -t PR -o ${DIR}/jt.PR --json -)
string(JSON logz GET "${out}" log_z)
string(JSON energy GET "${out}" energy)
expect_match("${logz}" "^27\\.5356")
expect_match("${energy}" "^$")
run(${PGM} 2 infer ${DEMO_MODEL} -t PR --json -)
expect_match("${err}" "--json -: the summary cannot share stdout with the solution")
