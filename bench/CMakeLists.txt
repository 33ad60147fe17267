add_subdirectory(pgm)
add_subdirectory(anchoring)
add_subdirectory(features)
add_subdirectory(bag)
