add_library(anchoring
  src/camera.cpp
)
add_library(anchoring::anchoring ALIAS anchoring)
target_include_directories(anchoring PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(anchoring PUBLIC cxx_std_20)
target_link_libraries(anchoring PUBLIC pgm::pgm features::features Eigen3::Eigen)
ca_set_warnings(anchoring)
