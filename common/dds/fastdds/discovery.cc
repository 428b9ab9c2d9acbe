#include "common/dds/fastdds/discovery.h"

#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <cstdio>

namespace fg::dds::fastdds {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

std::string hex_of(const rtps::octet* bytes, std::size_t size) {
  std::string out;
  char byte[3];
  for (std::size_t i = 0; i < size; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", bytes[i]);
    out += byte;
  }
  return out;
}

std::string prefix_hex(const rtps::GuidPrefix_t& prefix) { return hex_of(prefix.value, rtps::GuidPrefix_t::size); }

std::string guid_hex(const rtps::GUID_t& guid) {
  return prefix_hex(guid.guidPrefix) + hex_of(guid.entityId.value, rtps::EntityId_t::size);
}

template <class ProxyData>
DiscoveredEndpoint endpoint_of(const ProxyData& data, bool is_writer) {
  DiscoveredEndpoint out;
  out.topic = data.topicName().to_string();
  out.type_name = data.typeName().to_string();
  out.is_writer = is_writer;
  out.guid = guid_hex(data.guid());
  out.participant_guid_prefix = prefix_hex(data.guid().guidPrefix);
  out.vendor = rtps_vendor_name(data.guid().guidPrefix.value[0], data.guid().guidPrefix.value[1]);
  return out;
}

}  // namespace

void DiscoveryListener::set_own_prefix(const rtps::GuidPrefix_t& prefix) {
  const std::lock_guard<std::mutex> lock(mutex_);
  own_prefix_ = prefix_hex(prefix);
  participants_.erase(own_prefix_);
  for (auto it = endpoints_.begin(); it != endpoints_.end();) {
    it = it->second.participant_guid_prefix == own_prefix_ ? endpoints_.erase(it) : std::next(it);
  }
}

std::string DiscoveryListener::own_prefix() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return own_prefix_;
}

std::vector<DiscoveredParticipant> DiscoveryListener::participants() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DiscoveredParticipant> out;
  for (const auto& entry : participants_) {
    if (entry.first != own_prefix_) out.push_back(entry.second);
  }
  return out;
}

std::vector<DiscoveredEndpoint> DiscoveryListener::endpoints() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DiscoveredEndpoint> out;
  for (const auto& entry : endpoints_) {
    if (entry.second.participant_guid_prefix == own_prefix_) continue;
    DiscoveredEndpoint endpoint = entry.second;
    const auto participant = participants_.find(endpoint.participant_guid_prefix);
    if (participant != participants_.end()) {
      endpoint.participant_name = participant->second.name;
      endpoint.vendor =
          participant->second.vendor;  // its SPDP vendor id: the GUID prefix's is a hash under DDS Security
    }
    out.push_back(std::move(endpoint));
  }
  return out;
}

void DiscoveryListener::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                 rtps::ParticipantDiscoveryInfo&& info) {
  const std::string prefix = prefix_hex(info.info.m_guid.guidPrefix);
  const std::lock_guard<std::mutex> lock(mutex_);
  switch (info.status) {
    case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
      DiscoveredParticipant participant;
      participant.guid_prefix = prefix;
      participant.name = info.info.m_participantName.to_string();
      participant.vendor = rtps_vendor_name(info.info.m_VendorId[0], info.info.m_VendorId[1]);
      const auto& user_data = info.info.m_userData.data_vec();
      participant.identity = parse_identity(std::string(user_data.begin(), user_data.end()));
      participants_[prefix] = std::move(participant);
      break;
    }
    case rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      participants_.erase(prefix);
      for (auto it = endpoints_.begin(); it != endpoints_.end();) {
        it = it->second.participant_guid_prefix == prefix ? endpoints_.erase(it) : std::next(it);
      }
      break;
  }
}

void DiscoveryListener::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                rtps::ReaderDiscoveryInfo&& info) {
  update_endpoint(endpoint_of(info.info, false), info.status != rtps::ReaderDiscoveryInfo::REMOVED_READER);
}

void DiscoveryListener::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                               rtps::WriterDiscoveryInfo&& info) {
  update_endpoint(endpoint_of(info.info, true), info.status != rtps::WriterDiscoveryInfo::REMOVED_WRITER);
}

void DiscoveryListener::update_endpoint(DiscoveredEndpoint endpoint, bool present) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (present) endpoints_[endpoint.guid] = std::move(endpoint);
  else endpoints_.erase(endpoint.guid);
}

}  // namespace fg::dds::fastdds
