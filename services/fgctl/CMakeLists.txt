add_executable(fgctl main.cc sim_command.cc)
target_link_libraries(fgctl PRIVATE fg_record fg_config fg_control fg_cli)
fg_strict(fgctl)
