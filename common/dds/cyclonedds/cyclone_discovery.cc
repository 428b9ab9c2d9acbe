#include "common/dds/cyclonedds/cyclone_discovery.h"

#include <cstdio>
#include <map>

namespace fg::dds::cyclone {
namespace {

constexpr int kGuidPrefixBytes = 12;
constexpr std::size_t kMaxSamplesPerRead = 4096;

std::string prefix_hex(const dds_guid_t& guid) { return guid_hex(guid).substr(0, 2 * kGuidPrefixBytes); }

dds_entity_t builtin_reader(dds_entity_t participant, dds_entity_t topic, const char* what) {
  const dds_entity_t reader = dds_create_reader(participant, topic, nullptr, nullptr);
  if (reader < 0) {
    throw DdsError(std::string("Cyclone DDS: creating the built-in ") + what +
                   " reader failed: " + dds_strretcode(reader));
  }
  return reader;
}

// Calls visit(sample) for every alive instance the built-in reader holds, leaving them in place.
template <class Sample, class Visit>
void read_alive(dds_entity_t reader, Visit visit) {
  std::vector<void*> loans(kMaxSamplesPerRead, nullptr);
  std::vector<dds_sample_info_t> infos(kMaxSamplesPerRead);
  const dds_return_t n = dds_read_mask(reader, loans.data(), infos.data(), kMaxSamplesPerRead, kMaxSamplesPerRead,
                                       DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
  if (n < 0) throw DdsError(std::string("Cyclone DDS: reading a built-in topic failed: ") + dds_strretcode(n));
  for (dds_return_t i = 0; i < n; ++i) {
    if (infos[static_cast<std::size_t>(i)].valid_data)
      visit(*static_cast<const Sample*>(loans[static_cast<std::size_t>(i)]));
  }
  if (n > 0) dds_return_loan(reader, loans.data(), n);
}

DiscoveredParticipant participant_of(const dds_builtintopic_participant_t& sample) {
  DiscoveredParticipant out;
  out.guid_prefix = prefix_hex(sample.key);
  out.vendor = rtps_vendor_name(sample.key.v[0], sample.key.v[1]);
  char* name = nullptr;
  if (sample.qos != nullptr && dds_qget_entity_name(sample.qos, &name) && name != nullptr) {
    out.name = name;
    dds_free(name);
  }
  void* data = nullptr;
  size_t size = 0;
  if (sample.qos != nullptr && dds_qget_userdata(sample.qos, &data, &size) && data != nullptr) {
    out.identity = parse_identity(std::string(static_cast<const char*>(data), size));
    dds_free(data);
  }
  if (out.identity && !out.identity->vendor.empty()) out.vendor = out.identity->vendor;  // under DDS Security
  return out;
}

}  // namespace

std::string guid_hex(const dds_guid_t& guid) {
  std::string out;
  char byte[3];
  for (const unsigned char b : guid.v) {
    std::snprintf(byte, sizeof byte, "%02x", b);
    out += byte;
  }
  return out;
}

BuiltinDiscovery::BuiltinDiscovery(dds_entity_t participant) : participant_(participant) {
  dds_guid_t own{};
  const dds_return_t rc = dds_get_guid(participant, &own);
  if (rc < 0) throw DdsError(std::string("Cyclone DDS: reading the participant's GUID failed: ") + dds_strretcode(rc));
  own_prefix_ = prefix_hex(own);
}

BuiltinDiscovery::~BuiltinDiscovery() {
  for (const dds_entity_t reader : {participants_reader_, publications_reader_, subscriptions_reader_}) {
    if (reader > 0) dds_delete(reader);
  }
}

void BuiltinDiscovery::open_readers() {
  if (participants_reader_ > 0) return;
  participants_reader_ = builtin_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, "DCPSParticipant");
  publications_reader_ = builtin_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, "DCPSPublication");
  subscriptions_reader_ = builtin_reader(participant_, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, "DCPSSubscription");
}

std::vector<DiscoveredParticipant> BuiltinDiscovery::participants() {
  std::lock_guard<std::mutex> lock(mutex_);
  open_readers();
  std::vector<DiscoveredParticipant> out;
  read_alive<dds_builtintopic_participant_t>(participants_reader_, [&](const dds_builtintopic_participant_t& sample) {
    DiscoveredParticipant participant = participant_of(sample);
    if (participant.guid_prefix != own_prefix_) out.push_back(std::move(participant));
  });
  return out;
}

std::vector<DiscoveredEndpoint> BuiltinDiscovery::endpoints() {
  std::map<std::string, DiscoveredParticipant> known;
  for (DiscoveredParticipant& participant : participants()) known[participant.guid_prefix] = std::move(participant);
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DiscoveredEndpoint> out;
  const auto collect = [&](dds_entity_t reader, bool is_writer) {
    read_alive<dds_builtintopic_endpoint_t>(reader, [&](const dds_builtintopic_endpoint_t& sample) {
      DiscoveredEndpoint endpoint;
      endpoint.participant_guid_prefix = prefix_hex(sample.participant_key);
      if (endpoint.participant_guid_prefix == own_prefix_) return;
      endpoint.topic = sample.topic_name != nullptr ? sample.topic_name : "";
      endpoint.type_name = sample.type_name != nullptr ? sample.type_name : "";
      endpoint.is_writer = is_writer;
      endpoint.guid = guid_hex(sample.key);
      endpoint.vendor = rtps_vendor_name(sample.key.v[0], sample.key.v[1]);
      if (const auto p = known.find(endpoint.participant_guid_prefix); p != known.end()) {
        endpoint.participant_name = p->second.name;
        endpoint.vendor = p->second.vendor;
      }
      out.push_back(std::move(endpoint));
    });
  };
  collect(publications_reader_, true);
  collect(subscriptions_reader_, false);
  return out;
}

}  // namespace fg::dds::cyclone
