# Checks shared by the command-line test scripts of this folder
# (include(${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake)).

# run(program expected_status args...): runs the program and checks its exit
# status (compared as text, so a crash never passes for a number); sets out
# and err in the caller.
function(run program expected)
  execute_process(COMMAND ${program} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc STREQUAL "${expected}")
    message(FATAL_ERROR "${program} ${ARGN}: exit status ${rc}, expected ${expected}\n${out}${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

function(expect_match text regex)
  if(NOT text MATCHES "${regex}")
    message(FATAL_ERROR "expected a match of '${regex}' in:\n${text}")
  endif()
endfunction()

function(expect_no_match text regex)
  if(text MATCHES "${regex}")
    message(FATAL_ERROR "expected no match of '${regex}' in:\n${text}")
  endif()
endfunction()
