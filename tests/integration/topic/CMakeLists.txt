# `fgctl topic` and `fgctl node` against live systems, each test in its own private network
# namespace (fg_dds_test); and the container deployment's compose file checked against the build.
fg_dds_test(fgctl_topic_test LABEL integration TIMEOUT 300 SOURCES topic_test.cc LIBS fg_proto)
target_compile_definitions(fgctl_topic_test PRIVATE FG_BIN_DIR="$<TARGET_FILE_DIR:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(fgctl_topic_test fgctl)

# docker-compose config of deploy/docker-compose.yml, and every command it runs against the built
# binaries (skipped, exit 77, where docker-compose is not installed).
add_test(NAME compose_config
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compose_config_test.py
                 ${CMAKE_SOURCE_DIR}/deploy/docker-compose.yml $<TARGET_FILE_DIR:fgctl>
                 fg_plant_sim fg_perception fg_governor fg_nmpc fgctl)
set_tests_properties(compose_config PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 60)
