add_executable(pgm_app
  main.cpp
  infer_command.cpp
  compare_command.cpp
  convert_command.cpp
  train_command.cpp
  evaluate_command.cpp
  predict_command.cpp
  method_table.cpp
  crossval_command.cpp
  methods_command.cpp
)
set_target_properties(pgm_app PROPERTIES OUTPUT_NAME pgm)
target_link_libraries(pgm_app PRIVATE pgm::pgm CLI11::CLI11 nlohmann_json::nlohmann_json)
ca_set_warnings(pgm_app)
target_include_directories(pgm_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
