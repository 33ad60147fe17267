# A program run on bad input: it must exit with status 1 (an error it
# reports, not a crash or an abort), write exactly one line on stderr, and
# that line must match EXPECT (typically the file's name and the problem).
#   -DPROGRAM=<program> -DARGS=<arguments separated by |> -DEXPECT=<regex>
#   [-DMAKE_DIRECTORY=<dir to create first>] [-DWRITE_FILE=<file> -DCONTENT=<text>]
if(DEFINED MAKE_DIRECTORY)
  file(MAKE_DIRECTORY ${MAKE_DIRECTORY})
endif()
if(DEFINED WRITE_FILE)
  string(REPLACE "\\n" "\n" content "${CONTENT}")
  file(WRITE ${WRITE_FILE} "${content}")
endif()
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${PROGRAM} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit status 1, got '${rc}'; stderr: ${err}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines lines)
if(NOT lines EQUAL 1)
  message(FATAL_ERROR "expected one line on stderr, got ${lines}: ${err}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "stderr does not match '${EXPECT}': ${err}")
endif()
