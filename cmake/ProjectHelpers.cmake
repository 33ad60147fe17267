# Warnings used by every target of the project.
function(ca_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# ca_add_test(NAME name SOURCES a.cpp b.cpp LIBS lib1 lib2)
# One GoogleTest executable; every TEST in it becomes a CTest test.
function(ca_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  ca_set_warnings(${ARG_NAME})
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# ca_add_benchmark(NAME name SOURCES a.cpp LIBS lib1)
function(ca_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
  ca_set_warnings(${ARG_NAME})
endfunction()

# ca_version_header(TARGET pgm PREFIX PGM PATH pgm/version.hpp)
# Generates <build>/generated/<target>/include/PATH from cmake/version.hpp.in
# (macros PREFIX_VERSION_MAJOR, ..._STRING, ...) and adds it to the target's
# public headers; installed with them.
function(ca_version_header)
  cmake_parse_arguments(ARG "" "TARGET;PREFIX;PATH" "" ${ARGN})
  set(ca_version_prefix ${ARG_PREFIX})
  set(ca_version_name ${ARG_TARGET})
  set(dir ${PROJECT_BINARY_DIR}/generated/${ARG_TARGET}/include)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${dir}/${ARG_PATH} @ONLY)
  get_target_property(type ${ARG_TARGET} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${ARG_TARGET} INTERFACE $<BUILD_INTERFACE:${dir}>)
  else()
    target_include_directories(${ARG_TARGET} PUBLIC $<BUILD_INTERFACE:${dir}>)
  endif()
  get_filename_component(subdir ${ARG_PATH} DIRECTORY)
  install(FILES ${dir}/${ARG_PATH} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${subdir})
endfunction()
