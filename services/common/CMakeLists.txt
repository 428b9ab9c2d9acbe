# What the services share: the control stack of a scenario, control types <-> DDS messages, the
# service runtime (standard options, logging, stop signals), and a distributed run rebuilt from its
# recorded samples.
add_library(fg_service_common STATIC convert.cc runtime.cc run_assembly.cc plant_inputs.cc map_owner.cc writer_filter.cc
            controllers.cc mission.cc)
target_link_libraries(fg_service_common PUBLIC fg_control fg_config fg_cli fg_dds fg_record fg_topic_record)
fg_strict(fg_service_common)
