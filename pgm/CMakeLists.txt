# Every source under src/ is part of the library: a new method's .cpp needs no
# edit here (CONFIGURE_DEPENDS notices a new file at the next build).
file(GLOB pgm_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/detail/*.cpp)
add_library(pgm ${pgm_sources})
add_library(pgm::pgm ALIAS pgm)
# The header-only name tables of enums (pgm/enum_names.hpp) on their own, for
# the sources of libraries that do not link pgm (features).
add_library(pgm_enum_names INTERFACE)
target_include_directories(pgm_enum_names INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(pgm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pgm PUBLIC cxx_std_20)
target_link_libraries(pgm PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt Threads::Threads)
ca_set_warnings(pgm)
target_link_libraries(pgm PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(pgm PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME pgm)

install(TARGETS pgm EXPORT pgmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/pgm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
ca_version_header(TARGET pgm PREFIX PGM PATH pgm/version.hpp)
ca_umbrella_header(TARGET pgm PATH pgm/pgm.hpp HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include/pgm)
