add_executable(fg_plant_sim main.cc)
target_link_libraries(fg_plant_sim PRIVATE fg_service_common)
fg_strict(fg_plant_sim)
