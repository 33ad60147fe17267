# The pytest suite of the Python module pgm, against the module of the build tree
# (and, for the CRF tests that compare with the program, the pgm program).
set(python_pgm_cli "")
if(TARGET pgm_app)
  set(python_pgm_cli PGM_CLI=$<TARGET_FILE:pgm_app>)
endif()
add_test(NAME python_pgm
         COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                 CA_SOURCE_DIR=${PROJECT_SOURCE_DIR} ${python_pgm_cli}
                 ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.py ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
