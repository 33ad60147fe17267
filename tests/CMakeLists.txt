add_subdirectory(pgm)
add_subdirectory(features)
add_subdirectory(anchoring)
