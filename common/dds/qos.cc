#include "common/dds/qos.h"

#include <string>

namespace fg::dds {
namespace {

constexpr std::chrono::nanoseconds kCommandDeadline = std::chrono::milliseconds(75);
constexpr std::chrono::nanoseconds kRequestReplyLease = std::chrono::milliseconds(500);
constexpr int kReliableLogDepth = 64;

QosPolicy profile_defaults(QosProfile profile) {
  QosPolicy policy;
  switch (profile) {
    case QosProfile::kState:
      break;
    case QosProfile::kCommand:
      policy.deadline = kCommandDeadline;
      break;
    case QosProfile::kLatched:
      policy.durability = Durability::kTransientLocal;
      break;
    case QosProfile::kRequestReply:
      policy.liveliness_lease = kRequestReplyLease;
      break;
    case QosProfile::kStatus:
      policy.reliability = Reliability::kBestEffort;
      break;
    case QosProfile::kReliableLog:
      policy.history_depth = kReliableLogDepth;
      break;
  }
  return policy;
}

void require_positive(const std::optional<std::chrono::nanoseconds>& value, const char* what) {
  if (value && value->count() <= 0) {
    throw DdsError(std::string("QoS option ") + what + " must be positive, got " + std::to_string(value->count()) +
                   " ns");
  }
}

}  // namespace

QosPolicy resolve_qos(QosProfile profile, const QosOptions& options) {
  require_positive(options.deadline, "deadline");
  require_positive(options.liveliness_lease, "liveliness_lease");
  QosPolicy policy = profile_defaults(profile);
  if (options.deadline) policy.deadline = options.deadline;
  if (options.liveliness_lease) policy.liveliness_lease = options.liveliness_lease;
  if (options.unwatched) {
    if (options.deadline || options.liveliness_lease)
      throw DdsError("QoS option unwatched requests no deadline and no liveliness lease; do not set them too");
    policy.deadline.reset();
    policy.liveliness_lease.reset();
  }
  if (options.history_depth) {
    if (*options.history_depth < 1) {
      throw DdsError("QoS option history_depth must be at least 1, got " + std::to_string(*options.history_depth));
    }
    policy.history_depth = *options.history_depth;
  }
  policy.max_samples_per_instance = policy.history_depth;
  policy.max_samples = policy.max_instances * policy.history_depth;
  return policy;
}

}  // namespace fg::dds
