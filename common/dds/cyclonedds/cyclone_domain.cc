#include "common/dds/cyclonedds/cyclone_domain.h"

#include "common/dds/cyclonedds/cyclone_log.h"
#include "common/dds/cyclonedds/cyclone_types.h"
#include "common/dds/participant.h"

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

namespace fg::dds::cyclone {

// AutoReschedNackDelay: how soon a reader that NACKed missing samples NACKs again when the writer did
// not answer. Cyclone's default (1 s) made every late joiner across vendors (a Fast DDS governor
// joining Cyclone perception's latched map, and the other way) wait about 1 s for the history
// (tests/integration/dds/delivery_test.cc); 100 ms brings it to the ~20 ms of one vendor alone.
const char* const kLoopbackConfig =
    "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "<Internal><AutoReschedNackDelay>100ms</AutoReschedNackDelay></Internal></Domain></CycloneDDS>";

namespace {

struct Domain {
  dds_entity_t handle = 0;
  std::string config;
  std::string origin;  // the file, or "the built-in loopback configuration"
  int leases = 0;
};

std::mutex& registry_mutex() {
  static std::mutex mutex;
  return mutex;
}

std::map<int, Domain>& registry() {
  static std::map<int, Domain> domains;
  return domains;
}

std::string read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DdsError("Cyclone DDS config file '" + path + "' cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

DomainLease::DomainLease(int domain_id, const std::string& config_file) : domain_id_(domain_id) {
  const std::string config = config_file.empty() ? std::string(kLoopbackConfig) : read_config_file(config_file);
  const std::string origin = config_file.empty() ? "the built-in loopback configuration" : "'" + config_file + "'";
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto& domains = registry();
  const auto existing = domains.find(domain_id);
  if (existing != domains.end()) {
    if (existing->second.config != config) {
      throw DdsError("Cyclone DDS domain " + std::to_string(domain_id) + " already runs in this process with " +
                     existing->second.origin + "; cannot also use " + origin);
    }
    ++existing->second.leases;
    return;
  }
  dds_entity_t handle = 0;
  std::string complaint;
  {
    LogCapture capture;
    handle = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config.c_str());
    complaint = capture.text();
  }
  if (handle < 0) {
    throw DdsError("Cyclone DDS refused the configuration " + origin + " for domain " + std::to_string(domain_id) +
                   ": " + (complaint.empty() ? dds_strretcode(handle) : complaint));
  }
  domains[domain_id] = Domain{handle, config, origin, 1};
}

DomainLease::~DomainLease() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto& domains = registry();
  const auto it = domains.find(domain_id_);
  if (it == domains.end()) return;
  if (--it->second.leases == 0) {
    dds_delete(it->second.handle);
    domains.erase(it);
  }
}

}  // namespace fg::dds::cyclone
