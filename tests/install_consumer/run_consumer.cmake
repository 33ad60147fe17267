# Installs the build into a fresh prefix, then configures, builds and runs the
# consumer project of this folder against it, and checks what it prints.
#   cmake -DBUILD_DIR=<project build> -DSOURCE=<this folder> -DWORK=<scratch dir>
#         -DRECORDING=<recording dir> -DGENERATOR=<generator> -DCXX=<compiler>
#         -DC=<C compiler> [-DPROGRAMS=pgm|anchoring] -P run_consumer.cmake
foreach(var BUILD_DIR SOURCE WORK RECORDING GENERATOR CXX C)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is missing")
  endif()
endforeach()

set(prefix ${WORK}/prefix)
set(consumer_build ${WORK}/build)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# What the prefix must hold: the two packages, the libraries, the headers
# (with the umbrella and version headers) and the two programs.
foreach(f lib/cmake/pgm/pgmConfig.cmake lib/cmake/anchoring/anchoringConfig.cmake
          lib/cmake/anchoring/featuresTargets.cmake include/pgm/pgm.hpp include/pgm/version.hpp
          include/anchoring/anchoring.hpp include/anchoring/version.hpp include/anchoring/anchor.hpp
          include/anchoring/bag/conventions.hpp
          include/features/oriented_box.hpp)
  if(NOT EXISTS ${prefix}/${f})
    file(GLOB_RECURSE listing RELATIVE ${prefix} ${prefix}/*)
    message(FATAL_ERROR "the install lacks ${f}; it holds:\n${listing}")
  endif()
endforeach()
foreach(lib pgm features anchoring_core anchoring_recording anchoring_blackboard anchoring_simulation
            anchoring_evaluation anchoring_visual anchoring_bag)
  file(GLOB found ${prefix}/lib*/lib${lib}.a ${prefix}/lib*/*/lib${lib}.a)
  if(NOT found)
    message(FATAL_ERROR "the install lacks lib${lib}.a")
  endif()
endforeach()
file(READ ${prefix}/include/anchoring/png_file.hpp png_header)
if(png_header MATCHES "#include <cairo.h>")
  message(FATAL_ERROR "the installed anchoring/png_file.hpp includes <cairo.h>")
endif()

# The installed programs run.
string(REPLACE "|" ";" programs "${PROGRAMS}")
foreach(program IN LISTS programs)
  if(NOT EXISTS ${prefix}/bin/${program})
    message(FATAL_ERROR "the install lacks bin/${program}")
  endif()
  run("installed ${program} --help" ${prefix}/bin/${program} --help)
endforeach()

run("configuring the consumer" ${CMAKE_COMMAND} -S ${SOURCE} -B ${consumer_build} -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_C_COMPILER=${C}
    -DCMAKE_BUILD_TYPE=Release)
run("building the consumer" ${CMAKE_COMMAND} --build ${consumer_build} -j2)

run("running the consumer" ${consumer_build}/consumer ${RECORDING})
message(STATUS "consumer:\n${out}")
foreach(expect "versions: pgm [0-9]+\\.[0-9]+\\.[0-9]+, anchoring [0-9]+\\.[0-9]+\\.[0-9]+"
               "map: 1 1 1" "log Z: junction tree and brute force agree"
               "recording tiny: 9 categories, [1-9][0-9]* frames, [1-9][0-9]* fluents, [1-9][0-9]* anchors")
  if(NOT out MATCHES "${expect}")
    message(FATAL_ERROR "the consumer's output lacks '${expect}':\n${out}")
  endif()
endforeach()

run("running the core-only consumer" ${consumer_build}/consumer_core)
message(STATUS "consumer_core:\n${out}")
if(NOT out MATCHES "core [0-9.]+: anchors mug1 fork1, assignment 1 0")
  message(FATAL_ERROR "the core-only consumer printed:\n${out}")
endif()

run("running the bag consumer" ${consumer_build}/consumer_bag)
message(STATUS "consumer_bag:\n${out}")
if(NOT out MATCHES "bag: stamp 1\\.250000000, with(out)? ROS bags")
  message(FATAL_ERROR "the bag consumer printed:\n${out}")
endif()
