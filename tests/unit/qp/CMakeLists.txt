# Unit tests of the structured QP solver (common/control/qp).
add_library(fg_qp_dense_reference STATIC dense_reference.cc)
target_link_libraries(fg_qp_dense_reference PUBLIC fg_qp Eigen3::Eigen)
fg_strict(fg_qp_dense_reference)

# Random stage-structured QPs against the dense reference, and infeasible ones.
fg_unit_test(qp_random_test SOURCES qp_random_test.cc LIBS fg_qp fg_qp_dense_reference)
