#pragma once
// One Fast DDS DomainParticipant with the publisher, subscriber and topics its writers and readers
// share. Writers and readers hold it by shared_ptr, so it lives until the last of them and the
// Participant object are gone, whatever order the application destroys them in.
#include "common/dds/fastdds/discovery.h"
#include "common/dds/participant.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <map>
#include <mutex>
#include <string>

namespace fg::dds::fastdds {

class ParticipantCore {
 public:
  explicit ParticipantCore(const ParticipantConfig& config);  // throws DdsError
  ~ParticipantCore();
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  // The participant's topic of that name, created with the type (registered on first use) when
  // new. Throws DdsError when the name is taken by another type or Fast DDS refuses it.
  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const DiscoveryListener& discovery() const { return discovery_; }
  std::uint64_t run_id() const { return run_id_; }  // ParticipantConfig::run_id

 private:
  void destroy();

  std::uint64_t run_id_;
  DiscoveryListener discovery_;  // outlives participant_, whose listener it is
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex topics_mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace fg::dds::fastdds
