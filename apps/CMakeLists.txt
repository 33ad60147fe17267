
add_subdirectory(anchoring)
add_subdirectory(pgm)
