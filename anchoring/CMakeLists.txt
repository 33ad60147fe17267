# The anchoring library in parts (docs/architecture.md). Each part is a static
# library anchoring_<part> with its own folder <part>/include/anchoring/*.hpp
# and <part>/src/*.cpp; users write #include "anchoring/<header>.hpp" as
# before. Exported as anchoring::<part>; anchoring::anchoring links them all.
#
#   core        the paper's pipeline and the run driver   pgm, features, Eigen
#   recording   format v1 reader and writer, PCD clouds   core (+ PCL, private)
#   blackboard  fluents, SQLite store, YAML listings      core (+ SQLite, yaml-cpp)
#   simulation  the tabletop simulator                    recording
#   evaluation  training, track scoring, evaluation       recording
#   visual      replay page and PNGs                      core (+ cairo, private)

# ca_anchoring_part(NAME name SOURCES a.cpp ...): the part's library with its
# public headers, warnings, export name and install rules.
function(ca_anchoring_part)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES" ${ARGN})
  set(target anchoring_${ARG_NAME})
  add_library(${target} ${ARG_SOURCES})
  add_library(anchoring::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  ca_set_warnings(${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  install(TARGETS ${target} EXPORT anchoringTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/anchoring DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()

add_subdirectory(core)
add_subdirectory(recording)
add_subdirectory(blackboard)
add_subdirectory(simulation)
add_subdirectory(evaluation)
add_subdirectory(visual)

# The umbrella: every part, and anchoring/anchoring.hpp including every
# public header.
add_library(anchoring INTERFACE)
add_library(anchoring::anchoring ALIAS anchoring)
target_include_directories(anchoring INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(anchoring INTERFACE
  anchoring::core anchoring::recording anchoring::blackboard
  anchoring::simulation anchoring::evaluation anchoring::visual)
set_target_properties(anchoring PROPERTIES EXPORT_NAME anchoring)
install(TARGETS anchoring EXPORT anchoringTargets)
install(FILES include/anchoring/anchoring.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/anchoring)
add_subdirectory(bag)
