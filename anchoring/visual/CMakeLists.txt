# The replay page and PNG drawings (among them the evaluation's figures): the
# only part that links cairo, privately (anchoring/png_file.hpp declares
# cairo's handles without <cairo.h>).
ca_anchoring_part(NAME visual SOURCES
  src/replay.cpp
  src/png_file.cpp
  src/evaluation_figures.cpp
)
target_link_libraries(anchoring_visual PUBLIC anchoring::core PRIVATE Cairo::Cairo)
