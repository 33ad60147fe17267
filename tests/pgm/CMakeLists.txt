# Every <name>_test.cpp here is one GoogleTest program, pgm_<name>_test: a new
# method's test needs no edit here.
file(GLOB pgm_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${pgm_test_sources})
  get_filename_component(stem ${source} NAME_WE)
  ca_add_test(NAME pgm_${stem} SOURCES ${source} LIBS pgm::pgm)
endforeach()
if(TARGET pgm_app)
  add_test(NAME pgm_crf_programs
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/crf_programs_test.cmake)
  add_test(NAME pgm_predict_programs
           COMMAND ${CMAKE_COMMAND} -DPGM=$<TARGET_FILE:pgm_app> -DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/predict_programs_test.cmake)
endif()
