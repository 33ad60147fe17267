add_subdirectory(pgm)
add_subdirectory(anchoring)
