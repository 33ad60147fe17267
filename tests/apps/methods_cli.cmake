# The method registry at the command line: `pgm methods` (text, --json,
# --markdown), the docs' method table against `pgm methods --markdown`, help
# texts derived from the registry, `pgm compare`'s skips by capability, and
# the method options of `anchoring run`.
#   -DPGM=<program> -DANCHORING=<program or empty> -DSOURCE=<project source dir>
#   -DMODEL=<tests/apps/fixtures/small.uai> -DDIR=<work dir>
cmake_policy(SET CMP0054 NEW)
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
include(${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake)

set(methods brute-force junction-tree icm greedy-icm lbp trw-s graph-cut alpha-expansion alpha-beta-swap gibbs
            mean-field)

# The docs' table is the program's output, byte for byte.
run(${PGM} 0 methods --markdown)
set(markdown "${out}")
file(READ ${SOURCE}/docs/pgm/inference.md docs)
set(begin "<!-- pgm methods --markdown: begin -->\n")
set(end "<!-- pgm methods --markdown: end -->")
string(FIND "${docs}" "${begin}" b)
string(FIND "${docs}" "${end}" e)
if(b LESS 0 OR e LESS 0)
  message(FATAL_ERROR "docs/pgm/inference.md: the markers of the method table are missing")
endif()
string(LENGTH "${begin}" begin_length)
math(EXPR from "${b} + ${begin_length}")
math(EXPR length "${e} - ${from}")
string(SUBSTRING "${docs}" ${from} ${length} table)
if(NOT table STREQUAL markdown)
  file(WRITE ${DIR}/expected.md "${markdown}")
  file(WRITE ${DIR}/docs.md "${table}")
  message(FATAL_ERROR "docs/pgm/inference.md: the method table differs from `pgm methods --markdown` "
                      "(paste the program's output between the markers):\nprogram:\n${markdown}\ndocs:\n${table}")
endif()
foreach(m ${methods})
  expect_match("${markdown}" "\n\\| `${m}` \\|")
endforeach()
expect_match("${markdown}" "\n\\| `icm` \\| yes \\| no \\| no \\| no \\| any \\| no \\| `order=index\\\\\\|random` \\(index\\)")
expect_match("${markdown}" "\n\\| `graph-cut` \\| yes \\| no \\| no \\| yes \\| binary pairwise \\| binary submodular \\|")
expect_match("${markdown}" "\n\\| `mean-field` \\| yes \\| yes \\| lower bound \\|")

# Text: every method, its capabilities and each option with default and help.
run(${PGM} 0 methods)
foreach(m ${methods})
  expect_match("${out}" "(^|\n)${m}: ")
endforeach()
expect_match("${out}" "\n  max_sweeps=integer \\(default 1000\\): upper limit on sweeps per run")
expect_match("${out}" "\n  schedule=parallel\\|sequential\\|residual \\(default sequential\\): ")

# JSON: format and version, every method, typed defaults and choices.
run(${PGM} 0 methods --json -)
string(JSON format GET "${out}" format)
string(JSON version GET "${out}" version)
string(JSON count LENGTH "${out}" methods)
if(NOT format STREQUAL "pgm-methods" OR NOT version EQUAL 1 OR NOT count EQUAL 11)
  message(FATAL_ERROR "pgm methods --json -: format ${format}, version ${version}, ${count} methods:\n${out}")
endif()
string(JSON name GET "${out}" methods 4 name)
string(JSON exact GET "${out}" methods 4 capabilities exact)
string(JSON kind GET "${out}" methods 4 options 0 kind)
string(JSON third_choice GET "${out}" methods 4 options 0 choices 2)
string(JSON default_type TYPE "${out}" methods 4 options 4 default)
string(JSON default GET "${out}" methods 4 options 4 default)
if(NOT name STREQUAL "lbp" OR NOT exact STREQUAL "trees" OR NOT kind STREQUAL "choice" OR NOT third_choice STREQUAL "residual"
   OR NOT default_type STREQUAL "NUMBER" OR NOT default EQUAL 1000)
  message(FATAL_ERROR "pgm methods --json: lbp entry ${name} ${exact} ${kind} ${third_choice} ${default_type} ${default}")
endif()
run(${PGM} 0 methods --json ${DIR}/methods.json)
expect_match("${out}" "^brute-force: ")
file(READ ${DIR}/methods.json written)
string(JSON count LENGTH "${written}" methods)
if(NOT count EQUAL 11)
  message(FATAL_ERROR "pgm methods --json FILE: ${count} methods")
endif()
run(${PGM} 2 methods --json - --markdown)

# Help texts list the options and defaults of the registry.
run(${PGM} 0 infer --help)
expect_match("${out}" "lbp: loopy belief propagation")
expect_match("${out}" "max_iter=integer \\(default 1000\\)")
expect_match("${out}" "non_submodular=reject\\|truncate \\(default reject\\)")
run(${PGM} 0 compare --help)
expect_match("${out}" "mean-field")

# pgm infer: options are checked against the registry before any work.
run(${PGM} 2 infer ${MODEL} --task MAP --method icm -p max_sweps=3)
expect_match("${err}" "^pgm: icm: unknown parameter 'max_sweps' \\(known: order, start, max_sweeps, restarts, seed, max_seconds\\)")
run(${PGM} 2 infer ${MODEL} --task MAP --method lbp -p damping=lots)
expect_match("${err}" "^pgm: lbp: parameter 'damping' expects a number, got 'lots'")

# pgm compare: the 3-ary factor of small.uai rules out the pairwise-only
# methods by capability, with the reason; tasks a method does not compute are
# listed under the table and in the JSON.
run(${PGM} 0 compare ${MODEL})
expect_match("${out}" "\ntrw-s +MAP +skipped: trw-s takes pairwise models only; this one has a factor of 3 variables")
expect_match("${out}" "\ngraph-cut +MAP +skipped: graph-cut takes pairwise models only")
expect_match("${out}" "\nlbp +MAR ")
expect_match("${out}" "\nnot run for MAR \\(no marginals\\): icm, greedy-icm, trw-s, graph-cut, alpha-expansion, alpha-beta-swap\n")
expect_no_match("${out}" "\nicm +MAR")
run(${PGM} 0 compare ${MODEL} --methods icm,trw-s --json -)
string(JSON skipped GET "${out}" rows 1 skipped)
string(JSON not_run_method GET "${out}" not_run 0 method)
string(JSON not_run_task GET "${out}" not_run 0 task)
if(NOT skipped MATCHES "pairwise models only" OR NOT not_run_method STREQUAL "icm" OR NOT not_run_task STREQUAL "MAR")
  message(FATAL_ERROR "compare --json: skipped '${skipped}', not run ${not_run_method} ${not_run_task}:\n${out}")
endif()

if(ANCHORING)
  run(${ANCHORING} 0 run --help)
  expect_match("${out}" "--method-param")
  expect_match("${out}" "MAP methods \\(--method\\)")
  expect_match("${out}" "greedy-icm")
  expect_match("${out}" "max_sweeps=integer \\(default 1000\\)")
  expect_no_match("${out}" "greedy_icm|loopy_bp")
  run(${ANCHORING} 0 evaluate --help)
  expect_match("${out}" "lbp: loopy belief propagation")
  # Bad method options fail before any file is read.
  run(${ANCHORING} 2 run ${DIR}/no-recording --model ${DIR}/no-model.json --out ${DIR}/run --method-param bogus=1)
  expect_match("${err}" "^anchoring: icm: unknown parameter 'bogus'")
  run(${ANCHORING} 2 run ${DIR}/no-recording --model ${DIR}/no-model.json --out ${DIR}/run --method lbp
      --method-param damping=2)
  expect_match("${err}" "^anchoring: lbp: .*damping")
  run(${ANCHORING} 2 run ${DIR}/no-recording --model ${DIR}/no-model.json --out ${DIR}/run --method-param max_sweeps)
  expect_match("${err}" "^anchoring: --method-param 'max_sweeps': expected key=value")
  run(${ANCHORING} 2 run ${DIR}/no-recording --model ${DIR}/no-model.json --out ${DIR}/run --method loopy_bp)
  expect_match("${err}" "^anchoring: unknown inference method 'loopy_bp'")
endif()
