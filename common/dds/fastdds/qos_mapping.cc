#include "common/dds/fastdds/qos_mapping.h"

#include <cstdint>
#include <limits>

namespace fg::dds::fastdds {
namespace {

namespace fdds = eprosima::fastdds::dds;

// Fast DDS-specific: a reliable writer's heartbeat period. The default (3 s) let a Cyclone late
// joiner wait ≈ 3 s for TRANSIENT_LOCAL history; 100 ms brings it to ≈ 1 s (docs/DDS-NOTES.md).
constexpr std::chrono::milliseconds kHeartbeatPeriod{100};
// Fast DDS-specific: how long a reliable writer ignores a NACK of a sample it has just sent. At the
// default (0) every sample restarts a timer per reliable reader, which wakes the participant's
// event thread each time: four times a lockstep step in the governor alone (perf, sched_waking).
// A running timer is not restarted, so at 10 ms it wakes that thread at most 100 times a second. A
// NACK that comes within 10 ms of a sample's sending is ignored for it: a lost sample may wait one
// heartbeat (100 ms) longer for its repair.
constexpr std::chrono::milliseconds kNackSuppression{10};
// Fast DDS-specific: how often an AUTOMATIC writer asserts its liveliness, as a fraction of its
// lease. Fast DDS's default announcement period is infinite, Cyclone's writers assert on their own.
constexpr int kLivelinessAssertionsPerLease = 4;

fdds::ReliabilityQosPolicyKind reliability_kind(Reliability reliability) {
  return reliability == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
}

fdds::DurabilityQosPolicyKind durability_kind(Durability durability) {
  return durability == Durability::kTransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                   : fdds::VOLATILE_DURABILITY_QOS;
}

fdds::LivelinessQosPolicyKind liveliness_kind(LivelinessKind kind) {
  switch (kind) {
    case LivelinessKind::kAutomatic:
      return fdds::AUTOMATIC_LIVELINESS_QOS;
    case LivelinessKind::kManualByParticipant:
      return fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS;
    case LivelinessKind::kManualByTopic:
      return fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  }
  return fdds::AUTOMATIC_LIVELINESS_QOS;
}

// The policies readers and writers share, on either QoS class.
template <class EndpointQos>
void apply_common(const QosPolicy& policy, EndpointQos* qos) {
  qos->reliability().kind = reliability_kind(policy.reliability);
  qos->reliability().max_blocking_time = to_duration(policy.max_blocking_time);
  qos->durability().kind = durability_kind(policy.durability);
  qos->history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = policy.history_depth;
  qos->resource_limits().max_samples = policy.max_samples;
  qos->resource_limits().max_instances = policy.max_instances;
  qos->resource_limits().max_samples_per_instance = policy.max_samples_per_instance;
  qos->resource_limits().allocated_samples = policy.history_depth;
  qos->deadline().period = to_duration(policy.deadline);
  qos->liveliness().kind = liveliness_kind(policy.liveliness);
  qos->liveliness().lease_duration = to_duration(policy.liveliness_lease);
  // Fast DDS-specific: payloads are allocated on demand and reused, not preallocated at the type's
  // maximum size (an ObstacleMap can reach several MB), and no data sharing through /dev/shm.
  qos->endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  qos->data_sharing().off();
}

}  // namespace

eprosima::fastrtps::Duration_t to_duration(const std::optional<std::chrono::nanoseconds>& value) {
  if (!value) return eprosima::fastrtps::c_TimeInfinite;
  const std::int64_t ns = value->count() < 0 ? 0 : value->count();
  const std::int64_t seconds = ns / 1'000'000'000;
  if (seconds >= std::numeric_limits<std::int32_t>::max()) return eprosima::fastrtps::c_TimeInfinite;
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(seconds),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

fdds::DataWriterQos writer_qos(const QosPolicy& policy) {
  fdds::DataWriterQos qos;
  apply_common(policy, &qos);
  if (policy.liveliness_lease) {
    qos.liveliness().announcement_period = to_duration(*policy.liveliness_lease / kLivelinessAssertionsPerLease);
  } else {
    qos.liveliness().announcement_period = eprosima::fastrtps::c_TimeInfinite;
  }
  qos.reliable_writer_qos().times.heartbeatPeriod = to_duration(kHeartbeatPeriod);
  qos.reliable_writer_qos().times.nackSupressionDuration = to_duration(kNackSuppression);
  return qos;
}

fdds::DataReaderQos reader_qos(const QosPolicy& policy) {
  fdds::DataReaderQos qos;
  apply_common(policy, &qos);
  return qos;
}

}  // namespace fg::dds::fastdds
