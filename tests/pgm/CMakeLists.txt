ca_add_test(NAME pgm_factor_graph_test SOURCES factor_graph_test.cpp LIBS pgm::pgm)
ca_add_test(NAME pgm_graph_cut_test SOURCES graph_cut_test.cpp LIBS pgm::pgm)
ca_add_test(NAME pgm_alpha_expansion_test SOURCES alpha_expansion_test.cpp LIBS pgm::pgm)
ca_add_test(NAME pgm_alpha_beta_swap_test SOURCES alpha_beta_swap_test.cpp LIBS pgm::pgm)
