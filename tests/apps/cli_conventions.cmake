# The conventions both programs share (docs/pgm/cli.md, "Exit status and
# common flags"): --version, exit status 2 with one "PROGRAM: ..." line for a
# usage error and 1 for a runtime error, and the older flag names still
# accepted next to --out, --method and -q.
#   -DPGM=<program> -DANCHORING=<program> -DVERSION=<project version>
#   -DMODEL=<small .uai> -DDEMO=<data/demo> -DLISTING=<listing .yaml> -DWITH_PCL=ON|OFF -DDIR=<work dir>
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

include(${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake)

# One line on stderr, starting with the program's name.
function(expect_one_line text regex)
  if(NOT text MATCHES "^${regex}[^\n]*\n$")
    message(FATAL_ERROR "expected one line matching '^${regex}', got:\n${text}")
  endif()
endfunction()

string(REPLACE "." "\\." version_re "${VERSION}")

# --version: "PROGRAM VERSION" on stdout, status 0.
run(${PGM} 0 --version)
expect_match("${out}" "^pgm ${version_re}\n$")
run(${ANCHORING} 0 --version)
expect_match("${out}" "^anchoring ${version_re}\n$")

# Usage errors: status 2, one line with the prefix.
run(${PGM} 2 infer ${MODEL} --no-such-flag)
expect_one_line("${err}" "pgm: .*--no-such-flag")
run(${PGM} 2 infer)
expect_one_line("${err}" "pgm: .*MODEL")
run(${PGM} 2)
expect_one_line("${err}" "pgm: ")
run(${PGM} 2 infer ${MODEL} --method no-such-method)
expect_one_line("${err}" "pgm: unknown inference method 'no-such-method'")
run(${PGM} 2 infer ${MODEL} --task XYZ)
expect_one_line("${err}" "pgm: --task: ")
run(${PGM} 2 infer ${MODEL} --precision 40)
expect_one_line("${err}" "pgm: --precision")
run(${PGM} 2 compare ${MODEL} --exact-limit nope)
expect_one_line("${err}" "pgm: ")
run(${ANCHORING} 2 inspect ${RECORDING} --no-such-flag)
expect_one_line("${err}" "anchoring: .*--no-such-flag")
run(${ANCHORING} 2 run ${RECORDING} --model ${DEMO}/model.json --out ${DIR}/run --method no-such-method)
expect_one_line("${err}" "anchoring: unknown inference method 'no-such-method'")
run(${ANCHORING} 2 train ${RECORDING} --out ${DIR}/m.json --feature-set z)
expect_one_line("${err}" "anchoring: --feature-set: unknown similarity feature set 'z'")
run(${ANCHORING} 2 train ${RECORDING} --out ${DIR}/m.json --unary-mode z)
expect_one_line("${err}" "anchoring: --unary-mode: unknown unary mode 'z'")
run(${ANCHORING} 2 run ${RECORDING} --model ${DEMO}/model.json --out ${DIR}/run --association z)
expect_one_line("${err}" "anchoring: association method: ")
# The CRF flags whose values name something are checked while parsing.
run(${PGM} 2 train ${MODEL} --out ${DIR}/p.json --unary-mode z)
expect_one_line("${err}" "pgm: --unary-mode: unknown unary mode 'z'")
run(${PGM} 2 train ${MODEL} --out ${DIR}/p.json --ties z)
expect_one_line("${err}" "pgm: --ties: unknown weight tie 'z'")
run(${PGM} 2 crossval ${MODEL} --bias-tie z)
expect_one_line("${err}" "pgm: --bias-tie: unknown weight tie 'z'")
run(${PGM} 2 train ${MODEL} --out ${DIR}/p.json --select-rule z)
expect_one_line("${err}" "pgm: --select-rule: unknown selection rule 'z' \\(expected best, one-se, paired-se or prefer-default\\)")
run(${ANCHORING} 2 train ${RECORDING} --out ${DIR}/m.json --select-rule z)
expect_one_line("${err}" "anchoring: --select-rule: unknown selection rule 'z'")
run(${PGM} 2 crossval ${MODEL} --select-score z)
expect_one_line("${err}" "pgm: --select-score: unknown selection score 'z' \\(expected accuracy or log-loss\\)")
run(${ANCHORING} 2 evaluate ${DIR} --out ${DIR}/ev --select-score z)
expect_one_line("${err}" "anchoring: --select-score: unknown selection score 'z'")
if(EXISTS ${DIR}/m.json OR EXISTS ${DIR}/run OR EXISTS ${DIR}/p.json)
  message(FATAL_ERROR "a usage error left an output behind")
endif()
run(${ANCHORING} 2 blackboard ${DIR}/none.db changes --from 2 --to 1)
expect_one_line("${err}" "anchoring: --to must not be before --from")

# Runtime errors: status 1, one line naming the file.
run(${PGM} 1 infer ${DIR}/missing.uai)
expect_one_line("${err}" "pgm: .*missing\\.uai")
run(${PGM} 1 compare ${DIR}/missing.uai)
expect_one_line("${err}" "pgm: .*missing\\.uai")
run(${ANCHORING} 1 inspect ${DIR}/missing_recording)
expect_one_line("${err}" "anchoring: .*missing_recording")
run(${ANCHORING} 1 run ${RECORDING} --model ${DIR}/missing.json --out ${DIR}/run)
expect_one_line("${err}" "anchoring: .*missing\\.json")

# --help is a success.
run(${PGM} 0 infer --help)
run(${ANCHORING} 0 blackboard --help)

# pgm infer: --out, --output and -o name the same file; --inference is --method.
run(${PGM} 0 infer ${MODEL} --task MAR --out ${DIR}/a.MAR --quiet)
run(${PGM} 0 infer ${MODEL} --task MAR --output ${DIR}/b.MAR -q)
run(${PGM} 0 infer ${MODEL} --task MAR -o ${DIR}/c.MAR --inference junction-tree -q)
if(NOT err STREQUAL "")
  message(FATAL_ERROR "-q: expected nothing on stderr, got: ${err}")
endif()
foreach(f b c)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${DIR}/a.MAR ${DIR}/${f}.MAR RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "infer --out and the older names wrote different files (${f}.MAR)")
  endif()
endforeach()
run(${PGM} 0 infer ${MODEL} --task MAP --method icm --out ${DIR}/m1.MAP -q)
run(${PGM} 0 infer ${MODEL} --task MAP --inference icm --out ${DIR}/m2.MAP -q)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${DIR}/m1.MAP ${DIR}/m2.MAP RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "infer --method icm and --inference icm differ")
endif()
# pgm convert: --out, --output, -o.
foreach(flag --out --output -o)
  run(${PGM} 0 convert ${MODEL} ${flag} ${DIR}/conv${flag}.fg -q)
  if(NOT err STREQUAL "")
    message(FATAL_ERROR "convert -q: expected nothing on stderr, got: ${err}")
  endif()
endforeach()
# pgm compare: --method NAME is --methods NAME.
run(${PGM} 0 compare ${MODEL} --method icm)
if(NOT out MATCHES "\nicm +MAP " OR out MATCHES "\nlbp ")
  message(FATAL_ERROR "compare --method icm: expected the icm row alone:\n${out}")
endif()
# pgm compare -q prints no table.
run(${PGM} 0 compare ${MODEL} --methods icm -q)
if(NOT out STREQUAL "")
  message(FATAL_ERROR "compare -q: expected no table, got: ${out}")
endif()

# anchoring run: --method and --inference, -o and --out; -q silences progress.
run(${ANCHORING} 0 run ${RECORDING} --model ${DEMO}/model.json --out ${DIR}/run1 --method icm -q
    --progress-every 1)
if(NOT err STREQUAL "")
  message(FATAL_ERROR "run -q: expected nothing on stderr, got: ${err}")
endif()
run(${ANCHORING} 0 run ${RECORDING} --model ${DEMO}/model.json -o ${DIR}/run2 --inference icm -q
    --blackboard ${DIR}/bb.db)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${DIR}/run1/events.jsonl ${DIR}/run2/events.jsonl
                RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "run --method icm and --inference icm wrote different event logs")
endif()

# blackboard export: YAML by default; --yaml and --output still accepted.
run(${ANCHORING} 0 blackboard ${DIR}/bb.db export --out ${DIR}/default.yaml)
run(${ANCHORING} 0 blackboard ${DIR}/bb.db export --yaml --output ${DIR}/yaml.yaml)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${DIR}/default.yaml ${DIR}/yaml.yaml RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "blackboard export without --yaml differs from export --yaml")
endif()
file(READ ${DIR}/default.yaml listing)
expect_match("${listing}" "!Fluent")
run(${ANCHORING} 0 blackboard ${DIR}/bb2.db import ${LISTING} -q)
if(NOT err STREQUAL "")
  message(FATAL_ERROR "blackboard import -q: expected nothing on stderr, got: ${err}")
endif()

# `pgm train` and `anchoring train` share their learning defaults (docs/pgm/training.md,
# "Learning defaults of the two programs"): each flag
# both have shows the same default in --help.
run(${PGM} 0 train --help)
set(pgm_help "${out}")
run(${ANCHORING} 0 train --help)
set(anchoring_help "${out}")
function(help_default help flag result)
  if(flag STREQUAL "select-default")
    set(regex "NODE,EDGE \\(default ([^)]+)\\)")
  else()
    set(regex "--${flag} [^=\n]*=([^ \n]+)")
  endif()
  match_groups("${help}" "${regex}" "no default of --${flag} in:\n${help}" value)
  set(${result} "${value}" PARENT_SCOPE)
endfunction()
foreach(flag unary-mode l2-node l2-edge inner-folds select-rule select-default select-score max-evaluations)
  help_default("${pgm_help}" ${flag} p)
  help_default("${anchoring_help}" ${flag} a)
  if(NOT p STREQUAL a)
    message(FATAL_ERROR "--${flag}: pgm train's default is '${p}', anchoring train's '${a}'")
  endif()
endforeach()
