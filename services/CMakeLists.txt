add_subdirectory(fgctl)
