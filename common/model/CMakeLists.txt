add_library(fg_model STATIC planar_quadrotor.cc)
target_link_libraries(fg_model PUBLIC Eigen3::Eigen)
fg_strict(fg_model)
