add_library(features
  src/oriented_box.cpp
  src/table.cpp
  src/polygon.cpp
  src/unary_features.cpp
  src/pairwise_features.cpp
  src/similarity_features.cpp
  src/kth_scene.cpp
)
add_library(features::features ALIAS features)
target_include_directories(features PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(features PUBLIC cxx_std_20)
target_link_libraries(features PUBLIC Eigen3::Eigen)
ca_set_warnings(features)
target_link_libraries(features PRIVATE $<BUILD_INTERFACE:Boost::headers>)
# pgm's header-only enum name tables (pgm/enum_names.hpp), used by the
# sources only: features links nothing of pgm.
target_link_libraries(features PRIVATE $<BUILD_INTERFACE:pgm_enum_names>)
if(CA_WITH_PCL)
  target_sources(features PRIVATE src/table_extraction.cpp)
  target_include_directories(features SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(features PRIVATE ${PCL_DEFINITIONS})
  # The PCL libraries by file (cmake/FindPCLFiles.cmake), not by PCL's
  # imported targets: their interfaces drag in all of VTK (and VTK::mpi,
  # whose MPI::MPI_C target does not exist).
  target_link_libraries(features PRIVATE
    PCLFiles::segmentation PCLFiles::surface PCLFiles::sample_consensus
    PCLFiles::search PCLFiles::kdtree PCLFiles::common)
endif()

# Exported with the anchoring package (find_package(anchoring) gives
# features::features).
install(TARGETS features EXPORT featuresTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/features DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
