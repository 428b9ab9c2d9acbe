add_executable(fg_nmpc main.cc answer_faults.cc)
target_link_libraries(fg_nmpc PRIVATE fg_service_common)
fg_strict(fg_nmpc)
