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

# match_groups(TEXT REGEX WHAT OUT...): the first match of REGEX in TEXT,
# its groups 1, 2, ... into the OUT variables in order (a name may be "-"
# for a group not wanted); fails with the message WHAT when there is none.
function(match_groups text regex what)
  string(REGEX MATCH "${regex}" found "${text}")
  if(NOT found)
    message(FATAL_ERROR "${what}")
  endif()
  set(group 1)
  foreach(out IN LISTS ARGN)
    if(NOT out STREQUAL "-")
      set(${out} "${CMAKE_MATCH_${group}}" PARENT_SCOPE)
    endif()
    math(EXPR group "${group} + 1")
  endforeach()
endfunction()

function(expect_no_match text regex)
  if(text MATCHES "${regex}")
    message(FATAL_ERROR "expected no match of '${regex}' in:\n${text}")
  endif()
endfunction()
