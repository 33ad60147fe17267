add_library(anchoring
  src/camera.cpp
  src/anchor.cpp
  src/world_model.cpp
  src/assignment.cpp
  src/data_association.cpp
  src/removed_object_detector.cpp
  src/planar_grid.cpp
  src/scene_graph.cpp
  src/run_driver.cpp
)
add_library(anchoring::anchoring ALIAS anchoring)
target_include_directories(anchoring PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(anchoring PUBLIC cxx_std_20)
target_link_libraries(anchoring PUBLIC pgm::pgm features::features Eigen3::Eigen)
target_link_libraries(anchoring PUBLIC Boost::headers)
ca_set_warnings(anchoring)
target_sources(anchoring PRIVATE src/recording_reader.cpp src/recording_writer.cpp)
target_link_libraries(anchoring PRIVATE nlohmann_json::nlohmann_json)
if(CA_WITH_PCL)
  target_sources(anchoring PRIVATE src/point_cloud_io.cpp)
  target_include_directories(anchoring SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(anchoring PRIVATE ${PCL_DEFINITIONS})
  # By file, not by imported target: the targets' interfaces drag in VTK.
  target_link_libraries(anchoring PRIVATE $<TARGET_FILE:pcl_io> $<TARGET_FILE:pcl_common>)
else()
  target_sources(anchoring PRIVATE src/point_cloud_io_without_pcl.cpp)
endif()
target_sources(anchoring PRIVATE src/fluent.cpp src/fluent_listing.cpp src/blackboard_store.cpp src/blackboard.cpp)
target_link_libraries(anchoring PRIVATE SQLite::SQLite3 yaml-cpp)
find_library(CA_LIBLINEAR NAMES liblinear.a linear REQUIRED)
find_library(CA_BLAS NAMES blas REQUIRED)  # liblinear's dot products
target_sources(anchoring PRIVATE src/similarity.cpp)
target_link_libraries(anchoring PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(anchoring PRIVATE ${CA_LIBLINEAR} ${CA_BLAS})
target_sources(anchoring PRIVATE src/scene_features.cpp)
target_sources(anchoring PRIVATE src/recording_statistics.cpp src/simulator_scene.cpp src/simulator_render.cpp
  src/simulator.cpp)
target_sources(anchoring PRIVATE src/anchoring_model.cpp)
target_sources(anchoring PRIVATE src/anchoring_system.cpp src/training.cpp src/track_evaluation.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CA_CAIRO REQUIRED IMPORTED_TARGET cairo)  # PNG drawing of the replay and the evaluation figures
target_sources(anchoring PRIVATE src/replay.cpp src/png_file.cpp)
target_link_libraries(anchoring PUBLIC PkgConfig::CA_CAIRO)
target_sources(anchoring PRIVATE src/evaluation.cpp)
