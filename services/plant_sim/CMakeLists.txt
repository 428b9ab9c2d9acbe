# The plant simulator's loops, a library so that its unit tests run them over in-memory topics.
add_library(fg_plant_service STATIC plant_loops.cc)
target_link_libraries(fg_plant_service PUBLIC fg_service_common)
fg_strict(fg_plant_service)

add_executable(fg_plant_sim main.cc)
target_link_libraries(fg_plant_sim PRIVATE fg_plant_service)
fg_strict(fg_plant_sim)
