# The NMPC service's solver and its answer faults, a library so that its unit tests run it over
# in-memory topics.
add_library(fg_nmpc_service STATIC nmpc_service.cc answer_faults.cc)
target_link_libraries(fg_nmpc_service PUBLIC fg_service_common)
fg_strict(fg_nmpc_service)

add_executable(fg_nmpc main.cc)
target_link_libraries(fg_nmpc PRIVATE fg_nmpc_service)
fg_strict(fg_nmpc)
