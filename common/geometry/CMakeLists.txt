add_library(fg_geometry STATIC free_space_grid.cc obstacle_map.cc sensed_world.cc support.cc)
target_link_libraries(fg_geometry PUBLIC Eigen3::Eigen PRIVATE fcl)
fg_strict(fg_geometry)
