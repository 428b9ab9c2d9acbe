add_library(fg_geometry STATIC obstacle_map.cc support.cc)
target_link_libraries(fg_geometry PUBLIC Eigen3::Eigen PRIVATE fcl)
fg_strict(fg_geometry)
