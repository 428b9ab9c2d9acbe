#pragma once
// The vendor-neutral QosPolicy (common/dds/qos.h) as Fast DDS endpoint QoS. Every policy of
// QosPolicy is set explicitly, starting from the class defaults (never from an XML-loaded default
// profile), because Fast DDS's defaults differ from Cyclone's (a writer is transient-local and
// reliable by default).
#include "common/dds/qos.h"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <chrono>
#include <optional>

namespace fg::dds::fastdds {

eprosima::fastdds::dds::DataWriterQos writer_qos(const QosPolicy& policy);
eprosima::fastdds::dds::DataReaderQos reader_qos(const QosPolicy& policy);

// Empty → infinite; a timeout that does not fit Fast DDS's 32-bit seconds is infinite as well.
eprosima::fastrtps::Duration_t to_duration(const std::optional<std::chrono::nanoseconds>& value);

}  // namespace fg::dds::fastdds
