# ROS 1 bags (anchoring/bag, docs/anchoring/ros-bags.md).
ca_add_test(NAME bag_conventions_test SOURCES bag_conventions_test.cpp LIBS anchoring::bag)
if(CA_HAVE_ROSBAG)
  ca_add_test(NAME bag_round_trip_test SOURCES bag_round_trip_test.cpp LIBS anchoring::bag anchoring::anchoring)
  ca_add_test(NAME bag_malformed_test SOURCES bag_malformed_test.cpp LIBS anchoring::bag)
  # The bag part's own ROS layer makes the foreign bags.
  target_include_directories(bag_malformed_test PRIVATE ${PROJECT_SOURCE_DIR}/anchoring/bag/src)
  if(CA_BUILD_APPS)
    add_test(NAME bag_cli_test
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bag_cli_test.sh $<TARGET_FILE:anchoring_app>
                     ${CMAKE_CURRENT_SOURCE_DIR}/check_bag.py)
    set_tests_properties(bag_cli_test PROPERTIES TIMEOUT 120)
  endif()
endif()
