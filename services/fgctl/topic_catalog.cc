#include "services/fgctl/topic_catalog.h"

#include "services/fgctl/topic_tap.h"

#include <algorithm>
#include <map>

namespace fg::fgctl {
namespace {

constexpr int kHistoryDepth = 256;
constexpr int kObstacleMapHistoryDepth = 16;  // maps are large; the latest few are enough

template <class T>
class TypedTopicReader final : public TopicReader {
 public:
  TypedTopicReader(dds::Participant& participant, const TopicEntry& topic, const std::string& vehicle_id)
      : topic_(topic.name), skip_history_(topic.profile != dds::QosProfile::kLatched), joined_ns_(system_now_ns()) {
    dds::QosOptions options;
    options.history_depth = topic.type == dds::TypeId::kObstacleMap ? kObstacleMapHistoryDepth : kHistoryDepth;
    reader_ = participant.reader<T>(topic.name, topic.profile, options, {vehicle_id});
  }

  bool next(record::Sample* sample, std::chrono::nanoseconds timeout) override {
    T message;
    dds::SampleInfo info;
    const auto until = std::chrono::steady_clock::now() + timeout;
    do {
      const auto left = std::max<std::chrono::nanoseconds>(until - std::chrono::steady_clock::now(), {});
      if (!reader_->take_within(message, left, &info)) return false;
    } while ((skip_history_ && info.source_timestamp_ns > 0 && info.source_timestamp_ns < joined_ns_) ||
             repeated(info));
    const std::int64_t received = info.reception_timestamp_ns > 0 ? info.reception_timestamp_ns : system_now_ns();
    *sample = record::make_sample(message, topic_, received, info.source_timestamp_ns, info.writer);
    return true;
  }

  dds::ReaderStatus status() const override { return reader_->status(); }

 private:
  // A sample seen before (same writer, same source time) is shown once, should a vendor hand one
  // over twice. (The 25 "Hz" of a 20 Hz topic once blamed on that was a joining reader's resends:
  // rate_window.h.)
  bool repeated(const dds::SampleInfo& info) {
    if (info.source_timestamp_ns <= 0) return false;
    auto [last, inserted] = last_source_ns_.try_emplace(info.writer, info.source_timestamp_ns);
    if (inserted) return false;
    if (info.source_timestamp_ns <= last->second) return true;
    last->second = info.source_timestamp_ns;
    return false;
  }

  std::string topic_;
  bool skip_history_;
  std::int64_t joined_ns_;
  std::map<std::string, std::int64_t> last_source_ns_;  // per writer
  std::unique_ptr<dds::Reader<T>> reader_;
};

}  // namespace

const std::vector<TopicEntry>& fg_topics() {
  using dds::QosProfile;
  using dds::TypeId;
  namespace t = dds::topics;
  static const std::vector<TopicEntry> topics = {
      {t::kPlantState, TypeId::kPlantState, QosProfile::kState},
      {t::kControlCommand, TypeId::kControlCommand, QosProfile::kCommand},
      {t::kTarget, TypeId::kTargetReference, QosProfile::kLatched},
      {t::kObstacles, TypeId::kObstacleMap, QosProfile::kLatched},
      {t::kNmpcRequest, TypeId::kNmpcRequest, QosProfile::kRequestReply},
      {t::kNmpcSolution, TypeId::kNmpcSolution, QosProfile::kRequestReply},
      {t::kGovernorStatus, TypeId::kGovernorStatus, QosProfile::kStatus},
      {t::kSafety, TypeId::kSafetyStatus, QosProfile::kReliableLog},
  };
  return topics;
}

const TopicEntry* find_topic(const std::string& name) {
  for (const TopicEntry& topic : fg_topics()) {
    if (topic.name == name) return &topic;
  }
  return nullptr;
}

std::string known_topic_names() {
  std::string known;
  for (const TopicEntry& topic : fg_topics()) known += (known.empty() ? "" : ", ") + topic.name;
  return known;
}

std::string unknown_topic_message(const std::string& name) {
  return "unknown topic '" + name + "'; known topics: " + known_topic_names();
}

std::unique_ptr<TopicReader> open_topic_reader(dds::Participant& participant, const TopicEntry& topic,
                                               const std::string& vehicle_id) {
  switch (topic.type) {
    case dds::TypeId::kPlantState:
      return std::make_unique<TypedTopicReader<dds::PlantState>>(participant, topic, vehicle_id);
    case dds::TypeId::kControlCommand:
      return std::make_unique<TypedTopicReader<dds::ControlCommand>>(participant, topic, vehicle_id);
    case dds::TypeId::kTargetReference:
      return std::make_unique<TypedTopicReader<dds::TargetReference>>(participant, topic, vehicle_id);
    case dds::TypeId::kObstacleMap:
      return std::make_unique<TypedTopicReader<dds::ObstacleMap>>(participant, topic, vehicle_id);
    case dds::TypeId::kNmpcRequest:
      return std::make_unique<TypedTopicReader<dds::NmpcRequest>>(participant, topic, vehicle_id);
    case dds::TypeId::kNmpcSolution:
      return std::make_unique<TypedTopicReader<dds::NmpcSolution>>(participant, topic, vehicle_id);
    case dds::TypeId::kGovernorStatus:
      return std::make_unique<TypedTopicReader<dds::GovernorStatus>>(participant, topic, vehicle_id);
    case dds::TypeId::kSafetyStatus:
      return std::make_unique<TypedTopicReader<dds::SafetyStatus>>(participant, topic, vehicle_id);
  }
  throw dds::DdsError("no reader for topic " + topic.name);
}

}  // namespace fg::fgctl
