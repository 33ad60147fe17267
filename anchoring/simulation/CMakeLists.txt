# The tabletop simulator: scenes, rendering of organized clouds, recordings.
ca_anchoring_part(NAME simulation SOURCES
  src/simulator.cpp
  src/simulator_scene.cpp
  src/simulator_render.cpp
)
target_link_libraries(anchoring_simulation PUBLIC anchoring::core anchoring::recording
                      PRIVATE nlohmann_json::nlohmann_json)
