add_subdirectory(qp)
add_library(fg_control STATIC controller.cc nmpc/sqp.cc governor/navigation_field.cc governor/feasible_step.cc)
target_link_libraries(fg_control PUBLIC fg_model fg_geometry fg_qp Eigen3::Eigen)
fg_strict(fg_control)
