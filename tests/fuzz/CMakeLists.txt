# libFuzzer harnesses, one per reader (docs/fuzzing.md). Each harness is an
# object library defining LLVMFuzzerTestOneInput, linked twice:
#   <harness>_replay  with replay_main.cpp, any compiler: CTest replays the
#                     committed corpus and every reproducer through it;
#   <harness>_fuzzer  with -fsanitize=fuzzer, only when CA_FUZZ is ON (clang).
set(ca_fuzz_harnesses
  uai_model:pgm::pgm
  uai_evidence:pgm::pgm
  uai_solution:pgm::pgm
  fg:pgm::pgm
  crf_model:pgm::pgm
  crf_dataset:pgm::pgm
  recording:anchoring::recording
  kth_xml:features::features
  fluent_yaml:anchoring::blackboard
  pcd:anchoring::recording)
if(NOT CA_WITH_PCL)
  list(REMOVE_ITEM ca_fuzz_harnesses pcd:anchoring::recording)
endif()

set(ca_fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(ca_fuzz_reproducers ${CMAKE_CURRENT_SOURCE_DIR}/reproducers)

foreach(entry IN LISTS ca_fuzz_harnesses)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_library(${name}_harness OBJECT ${name}_fuzzer.cpp)
  target_link_libraries(${name}_harness PUBLIC ${lib})
  ca_set_warnings(${name}_harness)

  add_executable(${name}_replay replay_main.cpp)
  target_link_libraries(${name}_replay PRIVATE ${name}_harness)
  ca_set_warnings(${name}_replay)
  if(CA_BUILD_TESTS)
    add_test(NAME fuzz_replay_${name}
             COMMAND ${name}_replay ${ca_fuzz_corpus}/${name} ${ca_fuzz_reproducers}/${name})
  endif()

  if(CA_FUZZ)
    add_executable(${name}_fuzzer $<TARGET_OBJECTS:${name}_harness>)
    target_link_libraries(${name}_fuzzer PRIVATE ${lib})
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
