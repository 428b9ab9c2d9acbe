#pragma once
// The DomainParticipantQos of a ParticipantConfig: the built-in loopback-only, no-multicast
// configuration when no file is given, else the default participant profile of the given Fast DDS
// profiles XML file.
#include "common/dds/participant.h"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace fg::dds::fastdds {

// Throws DdsError naming the file when it is missing or Fast DDS refuses it.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const ParticipantConfig& config);

}  // namespace fg::dds::fastdds
