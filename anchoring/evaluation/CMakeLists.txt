# Training the pipeline's models on recordings, track scoring and the
# cross-validated evaluation of Section 5 with its report (results.json,
# report.md; the figures are drawn by the visual part).
ca_anchoring_part(NAME evaluation SOURCES
  src/training.cpp
  src/track_evaluation.cpp
  src/evaluation.cpp
  src/evaluation_report.cpp
)
target_link_libraries(anchoring_evaluation PUBLIC anchoring::core anchoring::recording)
