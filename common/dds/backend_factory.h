#pragma once
// The two vendor backends' entry points. Participant::create (participant.cc) picks one by
// ParticipantConfig::vendor; each is defined in its backend's library (common/dds/cyclonedds,
// common/dds/fastdds). Both throw DdsError on any failure.
#include "common/dds/participant.h"

#include <memory>

namespace fg::dds::detail {

std::unique_ptr<Participant> make_cyclonedds_participant(const ParticipantConfig& config);
std::unique_ptr<Participant> make_fastdds_participant(const ParticipantConfig& config);

}  // namespace fg::dds::detail
