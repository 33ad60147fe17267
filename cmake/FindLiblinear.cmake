# Finds liblinear, which ships no CMake package, and the BLAS its dot products
# call. Defines the imported target Liblinear::Liblinear.
# The anchoring package installs this file next to its config, so that a
# consumer links the static anchoring::core the same way the build does.
find_path(Liblinear_INCLUDE_DIR NAMES linear.h PATH_SUFFIXES liblinear)
find_library(Liblinear_LIBRARY NAMES liblinear.a linear)
find_library(Liblinear_BLAS_LIBRARY NAMES blas)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Liblinear
  REQUIRED_VARS Liblinear_LIBRARY Liblinear_INCLUDE_DIR Liblinear_BLAS_LIBRARY)
mark_as_advanced(Liblinear_INCLUDE_DIR Liblinear_LIBRARY Liblinear_BLAS_LIBRARY)

if(Liblinear_FOUND AND NOT TARGET Liblinear::Liblinear)
  add_library(Liblinear::Liblinear UNKNOWN IMPORTED)
  set_target_properties(Liblinear::Liblinear PROPERTIES
    IMPORTED_LOCATION "${Liblinear_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${Liblinear_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${Liblinear_BLAS_LIBRARY}")
endif()
