ca_add_test(NAME pgm_factor_graph_test SOURCES factor_graph_test.cpp LIBS pgm::pgm)
