# The blackboard (Section 4.4): fluents, their YAML listings, the SQLite store
# and the run observer that keeps it in step with the world model.
ca_anchoring_part(NAME blackboard SOURCES
  src/fluent.cpp
  src/fluent_listing.cpp
  src/blackboard_store.cpp
  src/blackboard.cpp
  src/blackboard_observer.cpp
)
target_link_libraries(anchoring_blackboard PUBLIC anchoring::core PRIVATE SQLite::SQLite3 yaml-cpp)
