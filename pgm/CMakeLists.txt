add_library(pgm
  src/factor_graph.cpp
  src/pairwise_model.cpp
  src/text_io.cpp
  src/output_file.cpp
  src/uai_format.cpp
  src/fg_format.cpp
  src/model_file.cpp
  src/brute_force.cpp
  src/junction_tree.cpp
  src/detail/binary_cut.cpp
  src/detail/label_domains.cpp
  src/graph_cut.cpp
  src/alpha_expansion.cpp
  src/alpha_beta_swap.cpp
  src/trw_s.cpp
  src/gibbs.cpp
  src/mean_field.cpp
  src/crf_model.cpp
  src/crf_graph.cpp
  src/crf_dataset.cpp
  src/training_objective.cpp
  src/detail/graph_objective.cpp
  src/likelihood.cpp
  src/detail/reweighted_bp.cpp
  src/detail/reweighted_likelihood.cpp
  src/bethe_likelihood.cpp
  src/trw_likelihood.cpp
  src/max_margin.cpp
  src/model_selection.cpp
  src/pseudo_likelihood.cpp
  src/crf_trainer.cpp
  src/crf_model_io.cpp
  src/crf_pipeline.cpp
  src/evaluation.cpp
  src/icm.cpp
  src/greedy_icm.cpp
  src/detail/lbp_pairwise_engine.cpp
  src/detail/lbp_general_engine.cpp
  src/loopy_bp.cpp
  src/methods.cpp
  src/task.cpp
)
add_library(pgm::pgm ALIAS pgm)
target_include_directories(pgm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pgm PUBLIC cxx_std_20)
target_link_libraries(pgm PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt Threads::Threads)
ca_set_warnings(pgm)
target_link_libraries(pgm PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(pgm PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME pgm)

install(TARGETS pgm EXPORT pgmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/pgm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
ca_version_header(TARGET pgm PREFIX PGM PATH pgm/version.hpp)
