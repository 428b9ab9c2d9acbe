# Perception's loop, a library so that its unit tests run it over in-memory topics.
add_library(fg_perception_service STATIC perception_loop.cc)
target_link_libraries(fg_perception_service PUBLIC fg_service_common)
fg_strict(fg_perception_service)

add_executable(fg_perception main.cc)
target_link_libraries(fg_perception PRIVATE fg_perception_service)
fg_strict(fg_perception)
