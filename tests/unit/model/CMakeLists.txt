fg_unit_test(model_test SOURCES planar_quadrotor_test.cc LIBS fg_model)
