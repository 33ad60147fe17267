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
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(features PUBLIC cxx_std_20)
target_link_libraries(features PUBLIC Eigen3::Eigen)
ca_set_warnings(features)
target_link_libraries(features PRIVATE Boost::headers)
if(CA_WITH_PCL)
  target_sources(features PRIVATE src/table_extraction.cpp)
  target_include_directories(features SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(features PRIVATE ${PCL_DEFINITIONS})
  # The PCL libraries by file, not by imported target: the targets' interfaces
  # drag in all of VTK (and VTK::mpi, whose MPI::MPI_C target does not exist).
  target_link_libraries(features PRIVATE
    $<TARGET_FILE:pcl_segmentation> $<TARGET_FILE:pcl_surface>
    $<TARGET_FILE:pcl_sample_consensus> $<TARGET_FILE:pcl_search>
    $<TARGET_FILE:pcl_kdtree> $<TARGET_FILE:pcl_common>)
endif()
