fg_unit_test(control_test SOURCES lqr_psc_test.cc dsm_test.cc navigation_field_test.cc LIBS fg_control)
