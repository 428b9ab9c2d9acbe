add_subdirectory(dds)
