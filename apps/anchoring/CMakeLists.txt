add_executable(anchoring_app
  main.cpp
  import_kth_command.cpp
  simulate_command.cpp
  inspect_command.cpp
  train_command.cpp
  run_command.cpp
  option_flags.cpp
)
set_target_properties(anchoring_app PROPERTIES OUTPUT_NAME anchoring)
target_link_libraries(anchoring_app PRIVATE anchoring::anchoring CLI11::CLI11)
ca_set_warnings(anchoring_app)
target_include_directories(anchoring_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_sources(anchoring_app PRIVATE blackboard_command.cpp)
target_sources(anchoring_app PRIVATE evaluate_command.cpp)
target_sources(anchoring_app PRIVATE import_bag_command.cpp export_bag_command.cpp)  # ROS 1 bags
target_link_libraries(anchoring_app PRIVATE anchoring::bag)
target_sources(anchoring_app PRIVATE export_crfd_command.cpp)
