if(CA_HAVE_ROSBAG)
  ca_add_benchmark(NAME bag_import_benchmark SOURCES bag_import_benchmark.cpp LIBS anchoring::bag anchoring::anchoring)
endif()
