# Finds cairo through pkg-config. Defines the imported target Cairo::Cairo.
# Installed with the anchoring package (anchoring::visual links it).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_Cairo QUIET IMPORTED_TARGET cairo)
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Cairo REQUIRED_VARS PC_Cairo_LINK_LIBRARIES VERSION_VAR PC_Cairo_VERSION)

if(Cairo_FOUND AND NOT TARGET Cairo::Cairo)
  add_library(Cairo::Cairo INTERFACE IMPORTED)
  set_target_properties(Cairo::Cairo PROPERTIES INTERFACE_LINK_LIBRARIES PkgConfig::PC_Cairo)
endif()
