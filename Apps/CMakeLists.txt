add_subdirectory(shapesim)
