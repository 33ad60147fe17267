
add_subdirectory(pgm)
