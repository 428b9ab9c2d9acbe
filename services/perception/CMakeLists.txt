add_executable(fg_perception main.cc)
target_link_libraries(fg_perception PRIVATE fg_service_common)
fg_strict(fg_perception)
