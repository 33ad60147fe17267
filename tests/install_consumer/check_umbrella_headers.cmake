# Checks that the umbrella headers include every public header: the generated
# pgm/pgm.hpp every pgm/include/pgm/*.hpp, and anchoring/anchoring.hpp every
# header of the six parts (anchoring/<part>/include/anchoring/*.hpp).
#   cmake -DSOURCE=<project source dir> -DBINARY=<build dir> -P check_umbrella_headers.cmake
function(check umbrella dir)
  file(READ ${umbrella} text)
  file(GLOB headers RELATIVE ${dir} ${dir}/*.hpp)
  get_filename_component(module ${dir} NAME)
  get_filename_component(self ${umbrella} NAME)
  foreach(h IN LISTS headers)
    if(NOT h STREQUAL self AND NOT text MATCHES "#include \"${module}/${h}\"")
      message(SEND_ERROR "${umbrella} does not include \"${module}/${h}\"")
    endif()
  endforeach()
endfunction()

check(${BINARY}/generated/pgm/include/pgm/pgm.hpp ${SOURCE}/pgm/include/pgm)
foreach(part core recording blackboard simulation evaluation visual)
  check(${SOURCE}/anchoring/include/anchoring/anchoring.hpp ${SOURCE}/anchoring/${part}/include/anchoring)
endforeach()
