add_subdirectory(pgm)
add_subdirectory(features)
add_subdirectory(anchoring)
add_subdirectory(bag)
add_subdirectory(apps)
add_subdirectory(fuzz)
if(ca_python_module)
  add_subdirectory(python)
endif()

# The installed packages used from outside the tree (tests/install_consumer):
# cmake --install into a fresh prefix, then find_package(pgm) and
# find_package(anchoring) from a small project that is built and run.
set(ca_installed_programs "")
if(TARGET pgm_app AND TARGET anchoring_app)
  set(ca_installed_programs "pgm|anchoring")
endif()
add_test(NAME install_consumer_builds_and_runs
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
                 -DRECORDING=${PROJECT_SOURCE_DIR}/data/fixtures/recordings/tiny
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DC=${CMAKE_C_COMPILER}
                 "-DPROGRAMS=${ca_installed_programs}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run_consumer.cmake)
set_tests_properties(install_consumer_builds_and_runs PROPERTIES TIMEOUT 300)
add_test(NAME umbrella_headers_include_every_public_header
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DBINARY=${PROJECT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/check_umbrella_headers.cmake)

# The C++ sources keep the layout of .clang-format (scripts/format.sh applies it).
find_program(CA_CLANG_FORMAT NAMES clang-format clang-format-14)
find_program(CA_GIT NAMES git)
if(CA_CLANG_FORMAT AND CA_GIT AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME sources_follow_the_clang_format_layout
           COMMAND ${CMAKE_COMMAND} -E env CLANG_FORMAT=${CA_CLANG_FORMAT}
                   bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
endif()
