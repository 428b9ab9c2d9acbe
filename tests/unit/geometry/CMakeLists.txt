fg_unit_test(geometry_obstacle_map_test
  SOURCES obstacle_map_spec_test.cc obstacle_map_distance_test.cc obstacle_map_broadphase_test.cc
  LIBS fg_geometry)
