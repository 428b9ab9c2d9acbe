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

std::string run_id_text(std::uint64_t run_id) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(run_id));
  return text;
}

std::optional<std::uint64_t> parse_run_id(std::string_view text) {
  if (text.empty() || text.size() > 16) return std::nullopt;
  std::uint64_t value = 0;
  for (const char c : text) {
    const int digit = c >= '0' && c <= '9'   ? c - '0'
                      : c >= 'a' && c <= 'f' ? c - 'a' + 10
                      : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                             : -1;
    if (digit < 0) return std::nullopt;
    value = value << 4 | static_cast<std::uint64_t>(digit);
  }
  return value;
}

std::string encode_identity(const ParticipantIdentity& identity) {
  return std::string(kIdentityTag) + " host=" + identity.host + " pid=" + std::to_string(identity.process_id) +
         " run=" + run_id_text(identity.run_id) + " claim=" + std::to_string(identity.domain_claim_ns) +
         (identity.vendor.empty() ? "" : " vendor=" + identity.vendor);
}

ParticipantIdentity own_identity(const ParticipantConfig& config) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return {host, static_cast<int>(getpid()), config.run_id, config.domain_claim_ns, vendor_name(config.vendor)};
}

std::optional<ParticipantIdentity> parse_identity(const std::string& user_data) {
  std::istringstream in(user_data);
  std::string tag, host_field, pid_field, run_field, claim_field;
  if (!(in >> tag >> host_field >> pid_field >> run_field >> claim_field) || tag != kIdentityTag) return std::nullopt;
  if (host_field.rfind("host=", 0) != 0 || pid_field.rfind("pid=", 0) != 0 || run_field.rfind("run=", 0) != 0 ||
      claim_field.rfind("claim=", 0) != 0)
    return std::nullopt;
  ParticipantIdentity out;
  out.host = host_field.substr(5);
  try {
    std::size_t used = 0;
    out.process_id = std::stoi(pid_field.substr(4), &used);
    if (used != pid_field.size() - 4) return std::nullopt;
    out.domain_claim_ns = std::stoll(claim_field.substr(6), &used);
    if (used != claim_field.size() - 6) return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  const std::optional<std::uint64_t> run = parse_run_id(run_field.substr(4));
  if (!run) return std::nullopt;
  out.run_id = *run;
  if (std::string vendor_field; in >> vendor_field) {
    if (vendor_field.rfind("vendor=", 0) != 0) return std::nullopt;
    out.vendor = vendor_field.substr(7);
  }
  return out;
}

}  // namespace fg::dds
