add_library(features
  src/oriented_box.cpp
  src/table.cpp
)
add_library(features::features ALIAS features)
target_include_directories(features PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(features PUBLIC cxx_std_20)
target_link_libraries(features PUBLIC Eigen3::Eigen)
ca_set_warnings(features)
