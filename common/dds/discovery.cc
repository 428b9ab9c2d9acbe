// The vendor-neutral parts of discovery (participant.h): vendor ids and the identity USER_DATA.
#include "common/dds/participant.h"

#include <unistd.h>

#include <cstdio>
#include <sstream>

namespace fg::dds {

namespace {
constexpr const char* kIdentityTag = "fgnmpc";
}  // namespace

std::string rtps_vendor_name(std::uint8_t high, std::uint8_t low) {
  if (high == 0x01 && low == 0x10) return vendor_name(Vendor::kCycloneDds);
  if (high == 0x01 && low == 0x0f) return vendor_name(Vendor::kFastDds);
  char id[24];
  std::snprintf(id, sizeof id, "vendor 0x%02x%02x", high, low);
  return id;
}

std::string participant_identity() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string(kIdentityTag) + " host=" + host + " pid=" + std::to_string(getpid());
}

bool parse_participant_identity(const std::string& user_data, std::string* host, int* process_id) {
  std::istringstream in(user_data);
  std::string tag, host_field, pid_field;
  if (!(in >> tag >> host_field >> pid_field) || tag != kIdentityTag) return false;
  if (host_field.rfind("host=", 0) != 0 || pid_field.rfind("pid=", 0) != 0) return false;
  try {
    *process_id = std::stoi(pid_field.substr(4));
  } catch (const std::exception&) {
    return false;
  }
  *host = host_field.substr(5);
  return true;
}

}  // namespace fg::dds
