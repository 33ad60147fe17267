add_subdirectory(pgm)
