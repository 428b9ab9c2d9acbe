#include "common/dds/fastdds/entities.h"

#include "common/dds/fastdds/qos_mapping.h"

#include <fastdds/dds/core/status/StatusMask.hpp>

#include <cstdio>
#include <thread>

namespace fg::dds::fastdds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

constexpr std::chrono::milliseconds kMatchPollPeriod{5};

// Polls until reached() or the timeout passes.
template <class Predicate>
bool poll_until(Predicate reached, std::chrono::nanoseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (reached()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(kMatchPollPeriod);
  }
}

// The writer's GUID as 32 lowercase hex digits, prefix then entity id (the RTPS byte order, as the
// Cyclone backend prints dds_guid_t).
std::string guid_hex(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::string out;
  char byte[3];
  for (const auto b : guid.guidPrefix.value) {
    std::snprintf(byte, sizeof byte, "%02x", b);
    out += byte;
  }
  for (const auto b : guid.entityId.value) {
    std::snprintf(byte, sizeof byte, "%02x", b);
    out += byte;
  }
  return out;
}

std::int64_t system_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

WriterEntity::WriterEntity(std::shared_ptr<ParticipantCore> core, fdds::Topic* topic, const QosPolicy& policy)
    : core_(std::move(core)), topic_name_(topic->get_name()) {
  writer_ = core_->publisher()->create_datawriter(topic, writer_qos(policy), nullptr, fdds::StatusMask::none());
  if (writer_ == nullptr) throw DdsError("Fast DDS could not create a writer on " + topic_name_);
}

WriterEntity::~WriterEntity() { core_->publisher()->delete_datawriter(writer_); }

void WriterEntity::write_sample(void* sample) {
  const ReturnCode code = writer_->write(sample, fdds::HANDLE_NIL);
  if (code != ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS failed writing on " + topic_name_ + " (return code " + std::to_string(code()) + ")");
  }
  ++written_;
}

WriterStatus WriterEntity::status() const {
  fdds::PublicationMatchedStatus matched;
  fdds::OfferedDeadlineMissedStatus deadline;
  fdds::LivelinessLostStatus liveliness;
  if (writer_->get_publication_matched_status(matched) != ReturnCode::RETCODE_OK ||
      writer_->get_offered_deadline_missed_status(deadline) != ReturnCode::RETCODE_OK ||
      writer_->get_liveliness_lost_status(liveliness) != ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS could not read the writer status of " + topic_name_);
  }
  WriterStatus out;
  out.matched_readers = matched.current_count;
  out.written = written_.load();
  out.deadline_missed = static_cast<std::uint64_t>(deadline.total_count);
  out.liveliness_lost = static_cast<std::uint64_t>(liveliness.total_count);
  return out;
}

bool WriterEntity::wait_for_readers(int count, std::chrono::nanoseconds timeout) {
  return poll_until([&] { return status().matched_readers >= count; }, timeout);
}

bool WriterEntity::wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
  return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode::RETCODE_OK;
}

void ReaderEntity::LivelinessListener::on_liveliness_changed(fdds::DataReader* /*reader*/,
                                                             const fdds::LivelinessChangedStatus& status) {
  alive = status.alive_count;
  if (status.not_alive_count_change > 0) lost += static_cast<std::uint64_t>(status.not_alive_count_change);
}

void ReaderEntity::LivelinessListener::on_data_available(fdds::DataReader* /*reader*/) { data_available(); }

ReaderEntity::ReaderEntity(std::shared_ptr<ParticipantCore> core, fdds::Topic* topic, const QosPolicy& policy,
                           const ReaderOptions& options)
    : core_(std::move(core)),
      topic_name_(topic->get_name()),
      options_(options),
      infinite_lease_(!policy.liveliness_lease.has_value()),
      liveliness_(options.on_data_available) {
  fdds::StatusMask mask = fdds::StatusMask::liveliness_changed();
  if (options.on_data_available) mask << fdds::StatusMask::data_available();
  reader_ = core_->subscriber()->create_datareader(topic, reader_qos(policy), &liveliness_, mask);
  if (reader_ == nullptr) throw DdsError("Fast DDS could not create a reader on " + topic_name_);
}

ReaderEntity::~ReaderEntity() {
  reader_->set_listener(nullptr);  // on_data_available was stopped by the typed reader's destructor
  core_->subscriber()->delete_datareader(reader_);
}

bool ReaderEntity::take_sample(void* sample, SampleInfo* info) {
  fdds::SampleInfo vendor_info;
  for (;;) {
    const ReturnCode code = reader_->take_next_sample(sample, &vendor_info);
    if (code == ReturnCode::RETCODE_NO_DATA) return false;
    if (code != ReturnCode::RETCODE_OK) {
      throw DdsError("Fast DDS failed taking from " + topic_name_ + " (return code " + std::to_string(code()) + ")");
    }
    if (!vendor_info.valid_data) continue;
    info->source_timestamp_ns = vendor_info.source_timestamp.to_ns();
    // Fast DDS stamps the arrival itself (system clock); taking may come later (a reader drained
    // after a pause would otherwise show a burst of arrivals microseconds apart).
    const std::int64_t arrived = vendor_info.reception_timestamp.to_ns();
    info->reception_timestamp_ns = arrived > 0 ? arrived : system_clock_ns();
    info->writer = guid_hex(vendor_info.sample_identity.writer_guid());
    return true;
  }
}

std::uint64_t WriterEntity::run_id() const { return core_->run_id(); }

bool ReaderEntity::accepts_run(std::uint64_t run_id) {
  if (core_->run_id() == 0 || run_id == core_->run_id()) return true;
  const std::lock_guard<std::mutex> lock(counts_mutex_);
  ++other_run_;
  return false;
}

bool ReaderEntity::accepts_vehicle(const std::string& vehicle_id, std::string* why) const {
  if (options_.vehicle_id.empty() || vehicle_id == options_.vehicle_id) return true;
  *why = "vehicle_id: '" + vehicle_id + "' is not this reader's vehicle '" + options_.vehicle_id + "'";
  return false;
}

void ReaderEntity::count_accepted() {
  const std::lock_guard<std::mutex> lock(counts_mutex_);
  ++received_;
}

void ReaderEntity::count_rejected(const std::string& type_name, const std::string& why) {
  const std::lock_guard<std::mutex> lock(counts_mutex_);
  ++rejected_;
  last_rejection_ = type_name + " on " + topic_name_ + ": " + why;
}

bool ReaderEntity::wait(std::chrono::nanoseconds timeout) {
  return reader_->wait_for_unread_message(to_duration(timeout));
}

ReaderStatus ReaderEntity::status() const {
  fdds::SubscriptionMatchedStatus matched;
  fdds::RequestedDeadlineMissedStatus deadline;
  fdds::SampleLostStatus lost;
  if (reader_->get_subscription_matched_status(matched) != ReturnCode::RETCODE_OK ||
      reader_->get_requested_deadline_missed_status(deadline) != ReturnCode::RETCODE_OK ||
      reader_->get_sample_lost_status(lost) != ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS could not read the reader status of " + topic_name_);
  }
  ReaderStatus out;
  out.matched_writers = matched.current_count;
  out.alive_writers = infinite_lease_ ? matched.current_count : liveliness_.alive.load();
  out.deadline_missed = static_cast<std::uint64_t>(deadline.total_count);
  out.liveliness_lost = liveliness_.lost.load();
  out.sample_lost = static_cast<std::uint64_t>(lost.total_count);
  const std::lock_guard<std::mutex> lock(counts_mutex_);
  out.received = received_;
  out.rejected = rejected_;
  out.other_run = other_run_;
  out.last_rejection = last_rejection_;
  return out;
}

bool ReaderEntity::wait_for_writers(int count, std::chrono::nanoseconds timeout) {
  return poll_until([&] { return status().matched_writers >= count; }, timeout);
}

}  // namespace fg::dds::fastdds
