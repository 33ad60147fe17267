# Recording format v1 (docs/anchoring/recording-format.md): the streaming
# reader, the writer, PCD clouds, and the statistics `inspect` prints.
ca_anchoring_part(NAME recording SOURCES
  src/recording_reader.cpp
  src/recording_writer.cpp
  src/recording_statistics.cpp
)
target_link_libraries(anchoring_recording PUBLIC anchoring::core PRIVATE nlohmann_json::nlohmann_json)
if(CA_WITH_PCL)
  target_sources(anchoring_recording PRIVATE src/point_cloud_io.cpp)
  target_include_directories(anchoring_recording SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(anchoring_recording PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(anchoring_recording PRIVATE PCLFiles::io PCLFiles::common)
else()
  target_sources(anchoring_recording PRIVATE src/point_cloud_io_without_pcl.cpp)
endif()
