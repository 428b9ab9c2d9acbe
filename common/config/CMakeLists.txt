add_library(fg_config STATIC scenario.cc)
target_link_libraries(fg_config PUBLIC fg_proto fg_geometry fg_model Eigen3::Eigen)
fg_strict(fg_config)
