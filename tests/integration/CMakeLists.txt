add_subdirectory(dds)
add_subdirectory(run)
add_subdirectory(topic)
add_subdirectory(netns)
