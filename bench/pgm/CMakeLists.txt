ca_add_benchmark(NAME pgm_icm_benchmark SOURCES icm_benchmark.cpp LIBS pgm::pgm)
ca_add_benchmark(NAME pgm_loopy_bp_benchmark SOURCES loopy_bp_benchmark.cpp LIBS pgm::pgm)
ca_add_benchmark(NAME pgm_pseudo_likelihood_benchmark SOURCES pseudo_likelihood_benchmark.cpp LIBS pgm::pgm)
ca_add_benchmark(NAME pgm_crf_training_benchmark SOURCES crf_training_benchmark.cpp LIBS pgm::pgm)
