add_executable(fg_nmpc main.cc)
target_link_libraries(fg_nmpc PRIVATE fg_service_common)
fg_strict(fg_nmpc)
