// Names of the API's enums and the run-time choice of vendor (participant.h, messages.h).
#include "common/dds/participant.h"

#include <cstdlib>

namespace fg::dds {

const char* vendor_name(Vendor vendor) {
  switch (vendor) {
    case Vendor::kCycloneDds:
      return "cyclonedds";
    case Vendor::kFastDds:
      return "fastdds";
  }
  return "unknown";
}

std::optional<Vendor> parse_vendor(std::string_view name) {
  if (name == "cyclonedds") return Vendor::kCycloneDds;
  if (name == "fastdds") return Vendor::kFastDds;
  return std::nullopt;
}

Vendor resolve_vendor(const std::string& flag_value) {
  std::string chosen = flag_value;
  std::string origin = "--dds-vendor";
  if (chosen.empty()) {
    const char* env = std::getenv("FG_DDS_VENDOR");
    if (env != nullptr && *env != '\0') {
      chosen = env;
      origin = "FG_DDS_VENDOR";
    }
  }
  if (chosen.empty()) return Vendor::kCycloneDds;
  if (const auto vendor = parse_vendor(chosen)) return *vendor;
  throw DdsError("unknown DDS vendor '" + chosen + "' (from " + origin + "); expected cyclonedds or fastdds");
}

const char* qos_profile_name(QosProfile profile) {
  switch (profile) {
    case QosProfile::kState:
      return "state";
    case QosProfile::kCommand:
      return "command";
    case QosProfile::kLatched:
      return "latched";
    case QosProfile::kRequestReply:
      return "request-reply";
    case QosProfile::kStatus:
      return "status";
    case QosProfile::kReliableLog:
      return "reliable-log";
  }
  return "unknown";
}

const char* type_name(TypeId id) {
  switch (id) {
    case TypeId::kPlantState:
      return TypeTraits<PlantState>::type_name;
    case TypeId::kControlCommand:
      return TypeTraits<ControlCommand>::type_name;
    case TypeId::kTargetReference:
      return TypeTraits<TargetReference>::type_name;
    case TypeId::kObstacleMap:
      return TypeTraits<ObstacleMap>::type_name;
    case TypeId::kNmpcRequest:
      return TypeTraits<NmpcRequest>::type_name;
    case TypeId::kNmpcSolution:
      return TypeTraits<NmpcSolution>::type_name;
    case TypeId::kGovernorStatus:
      return TypeTraits<GovernorStatus>::type_name;
    case TypeId::kSafetyStatus:
      return TypeTraits<SafetyStatus>::type_name;
  }
  return "unknown";
}

}  // namespace fg::dds
