# A project outside the tree that uses the installed packages, the way a user
# would: find_package(pgm) and find_package(anchoring) against a prefix
# (CMAKE_PREFIX_PATH). Built and run by run_consumer.cmake (CTest
# install_consumer_builds_and_runs).
cmake_minimum_required(VERSION 3.20)
project(install_consumer LANGUAGES C CXX)

find_package(pgm 0.1 REQUIRED)
find_package(anchoring 0.1 REQUIRED COMPONENTS core recording bag)

# Everything, through the umbrella target and the umbrella headers.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE anchoring::anchoring pgm::pgm)

# Only the pipeline: anchoring::core must link without the heavier parts.
add_executable(consumer_core core_main.cpp)
target_link_libraries(consumer_core PRIVATE anchoring::core)

# The ROS bag part on its own.
add_executable(consumer_bag bag_main.cpp)
target_link_libraries(consumer_bag PRIVATE anchoring::bag)
