include(GoogleTest)
# fg_unit_test(NAME SOURCES... LIBS libs... [DISABLED]): one gtest executable, its tests registered
# with CTest under the label "unit". DISABLED registers them as CTest shows them, "Not Run
# (Disabled)": for a test known to fail, with the reason beside the call.
function(fg_unit_test name)
  cmake_parse_arguments(ARG "DISABLED" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  fg_strict(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(ARG_DISABLED)
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISABLED TRUE DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
add_subdirectory(unit)
add_subdirectory(system)
