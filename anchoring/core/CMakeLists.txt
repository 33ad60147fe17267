# The paper's pipeline: anchors, association, removal detection, the scene
# graph and its features, joint recognition, the world model, the system and
# the run driver. Links pgm and features and nothing heavier; liblinear stays
# inside similarity.cpp.
ca_anchoring_part(NAME core SOURCES
  src/camera.cpp
  src/anchor.cpp
  src/world_model.cpp
  src/assignment.cpp
  src/data_association.cpp
  src/removed_object_detector.cpp
  src/planar_grid.cpp
  src/scene_graph.cpp
  src/scene_features.cpp
  src/similarity.cpp
  src/anchoring_model.cpp
  src/anchoring_system.cpp
  src/run_driver.cpp
)
target_link_libraries(anchoring_core
  PUBLIC pgm::pgm features::features Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
  PRIVATE Liblinear::Liblinear)
ca_version_header(TARGET anchoring_core PREFIX ANCHORING PATH anchoring/version.hpp)
