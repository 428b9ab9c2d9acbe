// Participant::create: the one place that picks a backend.
#include "common/dds/participant.h"

#include "common/dds/backend_factory.h"
#include "common/dds/config_file.h"

#include <string>

namespace fg::dds {

namespace {
constexpr int kMaxDomainId = 232;
}  // namespace

std::unique_ptr<Participant> Participant::create(const ParticipantConfig& config) {
  if (config.domain_id < 0 || config.domain_id > kMaxDomainId) {
    throw DdsError("DDS domain id " + std::to_string(config.domain_id) + " out of range 0.." +
                   std::to_string(kMaxDomainId));
  }
  if (config.security.enabled() && config.domain_id > kMaxSecureDomainId)
    throw DdsError("DDS domain id " + std::to_string(config.domain_id) + ": DDS Security covers domains 0.." +
                   std::to_string(kMaxSecureDomainId) +
                   " only (the governance's schema); take one of those, or run without security");
  if (!config.config_file.empty()) check_config_file(config.config_file, config.vendor);
  switch (config.vendor) {
    case Vendor::kCycloneDds:
      return detail::make_cyclonedds_participant(config);
    case Vendor::kFastDds:
      return detail::make_fastdds_participant(config);
  }
  throw DdsError("unknown DDS vendor value " + std::to_string(static_cast<int>(config.vendor)));
}

}  // namespace fg::dds
