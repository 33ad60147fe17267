# The Python module `pgm` (docs/pgm/python.md). Built into
# ${PROJECT_BINARY_DIR}/python, so that PYTHONPATH=build/python finds it, and
# installed to ${CA_PYTHON_INSTALL_DIR} under the install prefix.
pybind11_add_module(pgm_python MODULE NO_EXTRAS pgm_module.cpp crf_bindings.cpp)
target_link_libraries(pgm_python PRIVATE pgm::pgm)
target_compile_features(pgm_python PRIVATE cxx_std_20)
ca_set_warnings(pgm_python)
set_target_properties(pgm_python PROPERTIES
  OUTPUT_NAME pgm
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

set(CA_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the Python module pgm, relative to the install prefix")
install(TARGETS pgm_python LIBRARY DESTINATION ${CA_PYTHON_INSTALL_DIR})
