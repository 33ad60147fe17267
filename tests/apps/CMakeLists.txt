# Tests of the command-line programs: CTest runs them through CMake scripts.
if(TARGET pgm_app)
  set(pgm_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
  set(pgm_golden ${CMAKE_CURRENT_SOURCE_DIR}/golden)
  foreach(task MAR PR MAP)
    add_test(NAME pgm_app_infer_${task}_matches_golden
             COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DMODEL=${pgm_fixtures}/small.uai
                     -DTASK=${task} -DGOLDEN=${pgm_golden}/small.uai.${task}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/small.uai.${task}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/infer_golden.cmake)
    add_test(NAME pgm_app_infer_${task}_with_evidence_matches_golden
             COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DMODEL=${pgm_fixtures}/small.uai
                     -DTASK=${task} -DEVIDENCE=${pgm_fixtures}/small.evid
                     -DGOLDEN=${pgm_golden}/small_evid.uai.${task}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/small_evid.uai.${task}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/infer_golden.cmake)
  endforeach()
  add_test(NAME pgm_app_infer_brute_force_matches_golden
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DMODEL=${pgm_fixtures}/small.uai
                   -DTASK=MAR -DMETHOD=brute-force -DGOLDEN=${pgm_golden}/small.uai.MAR
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/small_bf.uai.MAR
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/infer_golden.cmake)
  add_test(NAME pgm_app_convert_round_trip
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DMODEL=${pgm_fixtures}/small.uai
                   -DGOLDEN=${pgm_golden}/small.uai.MAR -DDIR=${CMAKE_CURRENT_BINARY_DIR}/convert
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/convert_round_trip.cmake)
  add_test(NAME pgm_app_malformed_model_fails_with_file_and_line
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DMODEL=${pgm_fixtures}/truncated.uai
                   -DLINE=9 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/truncated.MAR
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/malformed_model.cmake)
  add_test(NAME pgm_app_compare_runs_on_the_demo_model
           COMMAND $<TARGET_FILE:pgm_app> compare ${PROJECT_SOURCE_DIR}/data/models/potts_4x4.uai)
  set_tests_properties(pgm_app_compare_runs_on_the_demo_model PROPERTIES
                       PASS_REGULAR_EXPRESSION "junction-tree +MAR +- +- +27\\.5356")
endif()
if(TARGET anchoring_app)
  add_test(NAME anchoring_app_blackboard_import_export_query
           COMMAND ${CMAKE_COMMAND} -DANCHORING=$<TARGET_FILE:anchoring_app>
                   -DFIXTURES=${PROJECT_SOURCE_DIR}/tests/anchoring/fixtures/blackboard
                   -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/golden/blackboard_listing2_export.yaml
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/blackboard
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/blackboard_cli.cmake)
endif()
if(TARGET anchoring_app)
  add_test(NAME anchoring_app_replay_page_draws_the_anchors_of_a_frame_in_chromium
           COMMAND ${CMAKE_COMMAND} -DANCHORING=$<TARGET_FILE:anchoring_app> -DDEMO=${PROJECT_SOURCE_DIR}/data/demo
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/replay -DFRAME=40
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_browser.cmake)
  set_tests_properties(anchoring_app_replay_page_draws_the_anchors_of_a_frame_in_chromium PROPERTIES
                       SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
