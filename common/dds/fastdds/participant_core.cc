#include "common/dds/fastdds/participant_core.h"

#include "common/dds/fastdds/participant_qos.h"

#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace fg::dds::fastdds {
namespace {
namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

// The topic names Cyclone DDS 0.10 accepts: a letter, '_' or '/', then letters, digits, '_' and
// '/'. Fast DDS accepts any string (even an empty one); holding it to the same rule keeps the two
// backends alike, and a topic Cyclone cannot create could not interoperate anyway.
bool is_portable_topic_name(const std::string& name) {
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '/'; };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (name.empty() || !letter(name.front())) return false;
  for (const char c : name) {
    if (!letter(c) && !digit(c)) return false;
  }
  return true;
}
}  // namespace

ParticipantCore::ParticipantCore(const ParticipantConfig& config) : run_id_(config.run_id) {
  const fdds::DomainParticipantQos qos = participant_qos(config);
  // Fast DDS 2.9 delivers between participants of one process by calling the reader on the
  // writer's thread. Two participants' event threads that announce their writers' liveliness at
  // once then each hold their own participant's PDP mutex and wait for the other's (about one run
  // in 15 hangs, both threads in WLPListener::onNewCacheChangeAdded: the ABBA of
  // eProsima/Fast-DDS#1950). Delivery through the loopback socket, as between processes, has no
  // such lock chain. Set before every participant, after any profiles file, which cannot turn it on again.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(config.domain_id), qos, &discovery_, fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw DdsError("Fast DDS could not create participant '" + config.name + "' on domain " +
                   std::to_string(config.domain_id));
  }
  discovery_.set_own_prefix(participant_->guid().guidPrefix);
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    destroy();
    throw DdsError("Fast DDS could not create the publisher and subscriber of participant '" + config.name + "'");
  }
}

ParticipantCore::~ParticipantCore() { destroy(); }

void ParticipantCore::destroy() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* ParticipantCore::topic(const std::string& name, fdds::TypeSupport type) {
  if (!is_portable_topic_name(name)) {
    throw DdsError("invalid topic name '" + name + "': letters, digits, '_' and '/' only, not starting with a digit");
  }
  const std::lock_guard<std::mutex> lock(topics_mutex_);
  const std::string type_name = type.get_type_name();
  if (const auto found = topics_.find(name); found != topics_.end()) {
    if (found->second->get_type_name() != type_name) {
      throw DdsError("topic '" + name + "' already has type " + found->second->get_type_name() + ", not " + type_name);
    }
    return found->second;
  }
  if (participant_->find_type(type_name).empty() && type.register_type(participant_) != ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS could not register type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("Fast DDS could not create topic '" + name + "' of type " + type_name);
  topics_.emplace(name, topic);
  return topic;
}

}  // namespace fg::dds::fastdds
