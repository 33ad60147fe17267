# Training the pipeline's models on recordings, track scoring and the
# cross-validated evaluation of Section 5.
ca_anchoring_part(NAME evaluation SOURCES
  src/training.cpp
  src/track_evaluation.cpp
  src/evaluation.cpp
)
target_link_libraries(anchoring_evaluation PUBLIC anchoring::core anchoring::recording)
