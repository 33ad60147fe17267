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
  # Bad input files: one line naming the file and the problem, exit status 1.
  set(bad ${CMAKE_CURRENT_BINARY_DIR}/bad_input)
  function(pgm_bad_input_test name args expect)
    add_test(NAME pgm_app_${name}
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:pgm_app> "-DARGS=${args}" "-DEXPECT=${expect}"
                     ${ARGN} -P ${CMAKE_CURRENT_SOURCE_DIR}/fails_naming_file.cmake)
  endfunction()
  pgm_bad_input_test(infer_on_a_directory_names_it "infer|${bad}/dir.uai|--task|MAR"
                     "^pgm: .*dir\\.uai: is a directory" -DMAKE_DIRECTORY=${bad}/dir.uai)
  pgm_bad_input_test(infer_with_a_directory_as_evidence_names_it
                     "infer|${pgm_fixtures}/small.uai|--evidence|${bad}/evid.d|--task|MAR"
                     "^pgm: .*evid\\.d: is a directory" -DMAKE_DIRECTORY=${bad}/evid.d)
  pgm_bad_input_test(train_on_a_directory_names_it "train|${bad}/data.d|--out|${bad}/m.json"
                     "^pgm: .*data\\.d: is a directory" -DMAKE_DIRECTORY=${bad}/data.d)
  pgm_bad_input_test(infer_on_a_factor_count_beyond_the_file_names_it "infer|${bad}/huge.uai|--task|MAR"
                     "^pgm: .*huge\\.uai:4: the file declares 600000000 factors"
                     -DWRITE_FILE=${bad}/huge.uai "-DCONTENT=MARKOV\\n1\\n2\\n600000000\\n")
  pgm_bad_input_test(infer_on_a_huge_sparse_fg_table_names_it "infer|${bad}/huge.fg|--task|MAR"
                     "^pgm: .*huge\\.fg:4: the table of factor 0 would be too large"
                     -DWRITE_FILE=${bad}/huge.fg "-DCONTENT=1\\n1\\n0\\n2000000000\\n0\\n")
  add_test(NAME pgm_app_infer_and_compare_report_bounds_truncation_and_json
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DFIXTURES=${pgm_fixtures}
                   -DDEMO_MODEL=${PROJECT_SOURCE_DIR}/data/models/potts_4x4.uai
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/inference_report
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/inference_report.cmake)
  add_test(NAME pgm_app_every_infer_and_compare_command_of_the_docs_runs
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DSOURCE=${PROJECT_SOURCE_DIR}
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/docs_commands
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands.cmake)
  set(methods_anchoring "")
  if(TARGET anchoring_app)
    set(methods_anchoring $<TARGET_FILE:anchoring_app>)
  endif()
  add_test(NAME pgm_app_methods_registry_drives_help_docs_table_and_compare_skips
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DANCHORING=${methods_anchoring}
                   -DSOURCE=${PROJECT_SOURCE_DIR} -DMODEL=${pgm_fixtures}/small.uai
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/methods_cli
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/methods_cli.cmake)
endif()
if(TARGET anchoring_app)
  add_test(NAME anchoring_app_inspect_rejects_a_huge_camera_naming_the_file
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:anchoring_app>
                   "-DARGS=inspect|${CMAKE_CURRENT_SOURCE_DIR}/fixtures/huge_camera"
                   "-DEXPECT=^anchoring: .*huge_camera/recording\\.jsonl:1: header: field 'camera': 100000x100000 is larger"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/fails_naming_file.cmake)
  if(CA_WITH_PCL)
    add_test(NAME anchoring_app_inspect_rejects_a_bare_pcd_data_line_naming_the_file
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:anchoring_app>
                     "-DARGS=inspect|${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bare_data_cloud"
                     "-DEXPECT=^anchoring: .*recording\\.jsonl:2: .*clouds/0\\.pcd': header line 11: DATA must be followed by"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/fails_naming_file.cmake)
  endif()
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
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/replay -DFRAME=40 -DVIEW_FRAME=32
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_browser.cmake)
  set_tests_properties(anchoring_app_replay_page_draws_the_anchors_of_a_frame_in_chromium PROPERTIES
                       SKIP_REGULAR_EXPRESSION "SKIP:")
  add_test(NAME anchoring_app_replay_page_shows_hidden_labels_on_hover_on_a_crowded_table_in_chromium
           COMMAND ${CMAKE_COMMAND} -DANCHORING=$<TARGET_FILE:anchoring_app>
                   -DMODEL=${PROJECT_SOURCE_DIR}/data/demo/model.json -DDIR=${CMAKE_CURRENT_BINARY_DIR}/replay_crowded
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_browser_crowded.cmake)
  set_tests_properties(anchoring_app_replay_page_shows_hidden_labels_on_hover_on_a_crowded_table_in_chromium
                       PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
if(TARGET pgm_app AND TARGET anchoring_app)
  add_test(NAME apps_outputs_never_destroy_inputs_and_data_never_names_paths
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DANCHORING=$<TARGET_FILE:anchoring_app>
                   -DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                   -DCRFD=${PROJECT_SOURCE_DIR}/tests/pgm/fixtures/crf_tiny.crfd
                   -DDEMO=${PROJECT_SOURCE_DIR}/data/demo -DKTH=${PROJECT_SOURCE_DIR}/data/fixtures/kth
                   -DLISTING=${PROJECT_SOURCE_DIR}/tests/anchoring/fixtures/blackboard/listing2.yaml
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/output_safety
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/output_safety.cmake)
endif()
if(TARGET anchoring_app AND Python3_EXECUTABLE)
  add_test(NAME scripts_make_desk_scenes_writes_scenes_import_kth_reads
           COMMAND ${CMAKE_COMMAND} -DANCHORING=$<TARGET_FILE:anchoring_app> -DPYTHON=${Python3_EXECUTABLE}
                   -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/make_desk_scenes.py
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/desk_scenes
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/desk_scenes.cmake)
endif()
if(TARGET pgm_app AND TARGET anchoring_app)
  add_test(NAME apps_reject_nan_and_negative_numeric_flags
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DANCHORING=$<TARGET_FILE:anchoring_app>
                   -DKTH=${PROJECT_SOURCE_DIR}/data/fixtures/kth
                   -DRECORDINGS=${PROJECT_SOURCE_DIR}/data/fixtures/recordings/tiny
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/number_flags
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/number_flags.cmake)
endif()
if(TARGET pgm_app AND TARGET anchoring_app)
  set(cli_args -DPGM=$<TARGET_FILE:pgm_app> -DANCHORING=$<TARGET_FILE:anchoring_app>
               -DMODEL=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/small.uai -DDEMO=${PROJECT_SOURCE_DIR}/data/demo
               -DWITH_PCL=${CA_WITH_PCL})
  add_test(NAME apps_version_exit_status_and_flag_names
           COMMAND ${CMAKE_COMMAND} ${cli_args} -DVERSION=${PROJECT_VERSION}
                   -DLISTING=${PROJECT_SOURCE_DIR}/tests/anchoring/fixtures/blackboard/listing2.yaml
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/cli_conventions
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_conventions.cmake)
  add_test(NAME apps_every_json_output_has_format_and_version
           COMMAND ${CMAKE_COMMAND} ${cli_args} -DCRFD=${PROJECT_SOURCE_DIR}/tests/pgm/fixtures/crf_tiny.crfd
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/json_outputs
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/json_outputs.cmake)
endif()
if(TARGET pgm_app AND TARGET anchoring_app)
  add_test(NAME apps_anchoring_export_crfd_then_pgm_crossval
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DANCHORING=$<TARGET_FILE:anchoring_app>
                   -DDEMO=${PROJECT_SOURCE_DIR}/data/demo -DWITH_PCL=${CA_WITH_PCL}
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/export_crfd
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/export_crfd.cmake)
endif()
