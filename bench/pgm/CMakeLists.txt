# Every <name>_benchmark.cpp here is one Google Benchmark program,
# pgm_<name>_benchmark: a new method's benchmark needs no edit here.
file(GLOB pgm_benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source ${pgm_benchmark_sources})
  get_filename_component(stem ${source} NAME_WE)
  ca_add_benchmark(NAME pgm_${stem} SOURCES ${source} LIBS pgm::pgm)
endforeach()
