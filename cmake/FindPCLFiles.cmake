# Finds PCL libraries as plain files: find_package(PCLFiles COMPONENTS io common)
# defines PCLFiles::io and PCLFiles::common. PCL's own imported targets carry
# all of VTK in their interfaces (and VTK::mpi, whose MPI::MPI_C target may
# not exist), so the project links the few PCL libraries it calls by file.
# The headers come from find_package(PCL) in the build; a consumer of the
# installed packages needs only the libraries, which this module finds.
include(FindPackageHandleStandardArgs)
set(PCLFiles_LIBRARIES)
foreach(_c IN LISTS PCLFiles_FIND_COMPONENTS)
  find_library(PCLFiles_${_c}_LIBRARY NAMES pcl_${_c} HINTS ${PCL_LIBRARY_DIRS})
  mark_as_advanced(PCLFiles_${_c}_LIBRARY)
  if(PCLFiles_${_c}_LIBRARY)
    set(PCLFiles_${_c}_FOUND TRUE)
    list(APPEND PCLFiles_LIBRARIES "${PCLFiles_${_c}_LIBRARY}")
    if(NOT TARGET PCLFiles::${_c})
      add_library(PCLFiles::${_c} UNKNOWN IMPORTED)
      set_target_properties(PCLFiles::${_c} PROPERTIES IMPORTED_LOCATION "${PCLFiles_${_c}_LIBRARY}")
    endif()
  else()
    set(PCLFiles_${_c}_FOUND FALSE)
  endif()
endforeach()
find_package_handle_standard_args(PCLFiles HANDLE_COMPONENTS REQUIRED_VARS PCLFiles_LIBRARIES)
unset(_c)
