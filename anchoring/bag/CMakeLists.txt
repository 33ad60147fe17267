# ROS 1 bags (docs/anchoring/ros-bags.md): `anchoring import-bag`,
# `anchoring export-bag` and `anchoring run --bag`. Needs Debian's ROS 1 bag
# stack (librosbag-dev, libsensor-msgs-dev, libgeometry-msgs-dev,
# libvisualization-msgs-dev, libtf2-msgs-dev; scripts/setup.sh installs them).
# Without them, or with -DCA_WITH_ROSBAG=OFF, the part builds and its
# functions report that the support was left out.
# -DCA_WITH_ROS=ON|OFF is taken as another name of it.
if(DEFINED CA_WITH_ROS)
  set(CA_WITH_ROSBAG ${CA_WITH_ROS} CACHE BOOL "Build the ROS 1 bag import and export (when the ROS packages are found)" FORCE)
endif()
option(CA_WITH_ROSBAG "Build the ROS 1 bag import and export (when the ROS packages are found)" ON)

set(ca_rosbag_found OFF)
if(CA_WITH_ROSBAG)
  find_path(CA_ROSBAG_INCLUDE_DIR rosbag/bag.h)
  find_path(CA_ROS_MSGS_INCLUDE_DIR NAMES visualization_msgs/MarkerArray.h)
  find_path(CA_ROS_SENSOR_MSGS_INCLUDE_DIR NAMES sensor_msgs/PointCloud2.h)
  find_path(CA_ROS_GEOMETRY_MSGS_INCLUDE_DIR NAMES geometry_msgs/PolygonStamped.h)
  find_path(CA_ROS_TF2_MSGS_INCLUDE_DIR NAMES tf2_msgs/TFMessage.h)
  # rosbag/bag.h includes pluginlib, whose Debian package is laid out the ROS 2 way.
  find_path(CA_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  find_path(CA_CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATH_SUFFIXES class_loader)
  find_path(CA_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
  find_path(CA_RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
  find_path(CA_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
  set(ca_ros_libraries)
  set(ca_ros_missing)
  foreach(lib rosbag_storage roslz4 rostime cpp_common roscpp_serialization console_bridge boost_filesystem)
    string(TOUPPER ${lib} upper)
    find_library(CA_ROS_${upper}_LIBRARY ${lib})
    if(CA_ROS_${upper}_LIBRARY)
      list(APPEND ca_ros_libraries ${CA_ROS_${upper}_LIBRARY})
    else()
      list(APPEND ca_ros_missing lib${lib})
    endif()
  endforeach()
  foreach(dir ROSBAG ROS_MSGS ROS_SENSOR_MSGS ROS_GEOMETRY_MSGS ROS_TF2_MSGS PLUGINLIB CLASS_LOADER RCPPUTILS
              RCUTILS AMENT_INDEX)
    if(NOT CA_${dir}_INCLUDE_DIR)
      list(APPEND ca_ros_missing "headers (${dir})")
    endif()
  endforeach()
  if(ca_ros_missing)
    message(WARNING "ROS bag support not built (import-bag, export-bag, run --bag report it): missing "
                    "${ca_ros_missing}. Debian: librosbag-dev libsensor-msgs-dev libgeometry-msgs-dev "
                    "libvisualization-msgs-dev libtf2-msgs-dev (scripts/setup.sh); -DCA_WITH_ROSBAG=OFF silences this")
  else()
    set(ca_rosbag_found ON)
  endif()
else()
  message(STATUS "ROS bag support off (CA_WITH_ROSBAG=OFF)")
endif()
set(CA_HAVE_ROSBAG ${ca_rosbag_found} PARENT_SCOPE)
set(CA_HAVE_ROSBAG ${ca_rosbag_found} CACHE INTERNAL "ROS bag support is built")

add_library(anchoring_bag
  src/conventions.cpp
  src/transform_buffer.cpp
)
add_library(anchoring::bag ALIAS anchoring_bag)
target_include_directories(anchoring_bag PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(anchoring_bag PUBLIC cxx_std_20)
target_link_libraries(anchoring_bag PUBLIC anchoring Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
ca_set_warnings(anchoring_bag)

if(ca_rosbag_found)
  # The ROS 1 message headers do not compile as C++20, so the one file that
  # includes them is built as C++17 on its own (src/ros_bag_io.hpp).
  add_library(anchoring_bag_ros OBJECT src/ros_bag_io.cpp)
  set_target_properties(anchoring_bag_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
                                                     POSITION_INDEPENDENT_CODE ON)
  target_include_directories(anchoring_bag_ros PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(anchoring_bag_ros SYSTEM PRIVATE
    ${CA_ROSBAG_INCLUDE_DIR} ${CA_ROS_MSGS_INCLUDE_DIR} ${CA_ROS_SENSOR_MSGS_INCLUDE_DIR}
    ${CA_ROS_GEOMETRY_MSGS_INCLUDE_DIR} ${CA_ROS_TF2_MSGS_INCLUDE_DIR} ${CA_PLUGINLIB_INCLUDE_DIR}
    ${CA_CLASS_LOADER_INCLUDE_DIR} ${CA_RCPPUTILS_INCLUDE_DIR} ${CA_RCUTILS_INCLUDE_DIR}
    ${CA_AMENT_INDEX_INCLUDE_DIR})
  target_link_libraries(anchoring_bag_ros PRIVATE Boost::headers)
  ca_set_warnings(anchoring_bag_ros)
  target_sources(anchoring_bag PRIVATE
    $<TARGET_OBJECTS:anchoring_bag_ros>
    src/rosbag_support.cpp
    src/bag_export.cpp
    src/bag_import.cpp
    src/marker_observer.cpp)
  target_link_libraries(anchoring_bag PRIVATE ${ca_ros_libraries})
else()
  target_sources(anchoring_bag PRIVATE src/without_rosbag.cpp)
endif()

# Installed and exported with the other parts: find_package(anchoring
# COMPONENTS bag) gives anchoring::bag (its ROS libraries, when built with
# them, are linked by their full paths).
set_target_properties(anchoring_bag PROPERTIES EXPORT_NAME bag)
install(TARGETS anchoring_bag EXPORT anchoringTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/anchoring DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
