// The Cyclone DDS backend: participant, typed writers and readers over idlc's C types.
#include "common/dds/backend_factory.h"
#include "common/dds/cyclonedds/cyclone_convert.h"
#include "common/dds/cyclonedds/cyclone_discovery.h"
#include "common/dds/cyclonedds/cyclone_domain.h"
#include "common/dds/cyclonedds/cyclone_log.h"
#include "common/dds/cyclonedds/cyclone_types.h"
#include "common/dds/qos.h"
#include "common/dds/stoppable_callback.h"
#include "common/dds/validate.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

namespace fg::dds::cyclone {
namespace {

constexpr std::chrono::milliseconds kMatchPollPeriod(5);

void check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw DdsError("Cyclone DDS: " + what + " failed: " + dds_strretcode(rc));
}

// The same for the calls of every sample and status poll: the message is put together only on failure.
void check(dds_return_t rc, const char* what, const std::string& topic) {
  if (rc < 0) check(rc, std::string(what) + " " + topic);
}

dds_entity_t checked_entity(dds_entity_t entity, const std::string& what) {
  check(entity, what);
  return entity;
}

dds_duration_t duration_of(const std::optional<std::chrono::nanoseconds>& value) {
  return value ? static_cast<dds_duration_t>(value->count()) : DDS_INFINITY;
}

// One dds_qos_t built from the vendor-neutral table (qos.h), policy by policy.
class Qos {
 public:
  explicit Qos(const QosPolicy& policy) : qos_(dds_create_qos()) {
    dds_qset_reliability(
        qos_, policy.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
        static_cast<dds_duration_t>(policy.max_blocking_time.count()));
    dds_qset_durability(qos_, policy.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                               : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, policy.history_depth);
    dds_qset_deadline(qos_, duration_of(policy.deadline));
    dds_qset_liveliness(qos_, liveliness_kind(policy.liveliness), duration_of(policy.liveliness_lease));
    dds_qset_resource_limits(qos_, policy.max_samples, policy.max_instances, policy.max_samples_per_instance);
    // Cyclone keeps a transient-local writer's samples for late joiners by DURABILITY_SERVICE's
    // history (default: keep last 1), not by HISTORY: give it the same depth, as Fast DDS has.
    dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, policy.history_depth, policy.max_samples,
                                policy.max_instances, policy.max_samples_per_instance);
  }
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  const dds_qos_t* get() const { return qos_; }

 private:
  static dds_liveliness_kind_t liveliness_kind(LivelinessKind kind) {
    switch (kind) {
      case LivelinessKind::kAutomatic:
        return DDS_LIVELINESS_AUTOMATIC;
      case LivelinessKind::kManualByParticipant:
        return DDS_LIVELINESS_MANUAL_BY_PARTICIPANT;
      case LivelinessKind::kManualByTopic:
        return DDS_LIVELINESS_MANUAL_BY_TOPIC;
    }
    return DDS_LIVELINESS_AUTOMATIC;
  }
  dds_qos_t* qos_;
};

// Polls until `reached()` or the timeout passes.
template <class Predicate>
bool poll_until(Predicate reached, std::chrono::nanoseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (reached()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(kMatchPollPeriod);
  }
}

template <class T>
class CycloneWriter final : public detail::WriterBackend {
 public:
  CycloneWriter(dds_entity_t participant, dds_entity_t topic, const std::string& topic_name, const QosPolicy& policy,
                std::uint64_t run_id)
      : topic_name_(topic_name), run_id_(run_id) {
    const Qos qos(policy);
    writer_ =
        checked_entity(dds_create_writer(participant, topic, qos.get(), nullptr), "creating a writer on " + topic_name);
  }
  ~CycloneWriter() override { dds_delete(writer_); }
  CycloneWriter(const CycloneWriter&) = delete;
  CycloneWriter& operator=(const CycloneWriter&) = delete;

  void write(const void* message) override {
    const T& sample = *static_cast<const T*>(message);
    std::string why;
    if (!validate(sample, &why)) {
      throw DdsError(std::string("refusing to write an invalid ") + TypeTraits<T>::type_name + " on " + topic_name_ +
                     ": " + why);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    typename Wire<T>::C wire{};
    Wire<T>::to_wire(sample, &wire, &scratch_);
    if (run_id_ != 0) wire.run_id = run_id_;
    check(dds_write(writer_, &wire), "writing on", topic_name_);
    ++written_;
  }

  WriterStatus status() const override {
    WriterStatus out;
    dds_publication_matched_status_t matched{};
    dds_offered_deadline_missed_status_t deadline{};
    dds_liveliness_lost_status_t liveliness{};
    check(dds_get_publication_matched_status(writer_, &matched), "reading the matched status of", topic_name_);
    check(dds_get_offered_deadline_missed_status(writer_, &deadline), "reading the deadline status of", topic_name_);
    check(dds_get_liveliness_lost_status(writer_, &liveliness), "reading the liveliness status of", topic_name_);
    out.matched_readers = static_cast<int>(matched.current_count);
    out.written = written_.load();
    out.deadline_missed = deadline.total_count;
    out.liveliness_lost = liveliness.total_count;
    return out;
  }

  bool wait_for_readers(int count, std::chrono::nanoseconds timeout) override {
    return poll_until([&] { return status().matched_readers >= count; }, timeout);
  }

  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return dds_wait_for_acks(writer_, static_cast<dds_duration_t>(timeout.count())) == DDS_RETCODE_OK;
  }

 private:
  std::string topic_name_;
  std::uint64_t run_id_;
  dds_entity_t writer_ = 0;
  std::mutex mutex_;
  WireScratch scratch_;
  std::atomic<std::uint64_t> written_{0};
};

// What the reader's listener serves: liveliness transitions, counted (the status itself only holds
// current counts), and ReaderOptions::on_data_available.
struct ListenerState {
  explicit ListenerState(std::function<void()> callback) : data_available(std::move(callback)) {}
  std::atomic<int> alive{0};
  std::atomic<std::uint64_t> lost{0};
  detail::StoppableCallback data_available;
};

void on_liveliness_changed(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
  auto* state = static_cast<ListenerState*>(arg);
  state->alive = static_cast<int>(status.alive_count);
  if (status.not_alive_count_change > 0) state->lost += static_cast<std::uint64_t>(status.not_alive_count_change);
}

void on_data_available(dds_entity_t, void* arg) { static_cast<ListenerState*>(arg)->data_available(); }

template <class T>
class CycloneReader final : public detail::ReaderBackend {
 public:
  CycloneReader(dds_entity_t participant, dds_entity_t topic, const std::string& topic_name, const QosPolicy& policy,
                const ReaderOptions& options, std::uint64_t run_id)
      : topic_name_(topic_name),
        options_(options),
        run_id_(run_id),
        listener_state_(std::make_unique<ListenerState>(options.on_data_available)),
        drops_before_(deserialisation_drops(topic_name).count),
        drops_seen_(drops_before_) {
    const Qos qos(policy);
    dds_listener_t* listener = dds_create_listener(listener_state_.get());
    dds_lset_liveliness_changed(listener, &on_liveliness_changed);
    if (listener_state_->data_available.was_set()) dds_lset_data_available(listener, &on_data_available);
    reader_ = dds_create_reader(participant, topic, qos.get(), listener);
    dds_delete_listener(listener);
    checked_entity(reader_, "creating a reader on " + topic_name);
    waitset_ = checked_entity(dds_create_waitset(participant), "creating a waitset for " + topic_name);
    condition_ = checked_entity(dds_create_readcondition(reader_, DDS_ANY_STATE), "creating a read condition");
    check(dds_waitset_attach(waitset_, condition_, 0), "attaching the read condition");
  }
  ~CycloneReader() override {
    listener_state_->data_available.stop();
    dds_delete(waitset_);
    dds_delete(reader_);
  }
  CycloneReader(const CycloneReader&) = delete;
  CycloneReader& operator=(const CycloneReader&) = delete;

  bool take(void* message, SampleInfo* info) override {
    T& out = *static_cast<T*>(message);
    std::lock_guard<std::mutex> lock(mutex_);
    for (;;) {
      void* loan[1] = {nullptr};
      dds_sample_info_t sample_info[1];
      const dds_return_t n = dds_take(reader_, loan, sample_info, 1, 1);
      check(n, "taking from", topic_name_);
      if (n == 0) return false;
      const bool accepted = sample_info[0].valid_data && accept(*static_cast<const typename Wire<T>::C*>(loan[0]), out);
      const dds_instance_handle_t publication = sample_info[0].publication_handle;
      const dds_time_t source_time = sample_info[0].source_timestamp;
      dds_return_loan(reader_, loan, n);
      if (!accepted) continue;
      ++received_;
      if (info != nullptr) {
        info->source_timestamp_ns = source_time;
        info->reception_timestamp_ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
        info->writer = writer_guid(publication);
      }
      return true;
    }
  }

  bool wait(std::chrono::nanoseconds timeout) override {
    const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(timeout.count()));
    check(n, "waiting on", topic_name_);
    return n > 0;
  }

  ReaderStatus status() const override {
    ReaderStatus out;
    dds_subscription_matched_status_t matched{};
    dds_requested_deadline_missed_status_t deadline{};
    dds_sample_lost_status_t lost{};
    check(dds_get_subscription_matched_status(reader_, &matched), "reading the matched status of", topic_name_);
    check(dds_get_requested_deadline_missed_status(reader_, &deadline), "reading the deadline status of", topic_name_);
    check(dds_get_sample_lost_status(reader_, &lost), "reading the sample-lost status of", topic_name_);
    out.matched_writers = static_cast<int>(matched.current_count);
    out.alive_writers = listener_state_->alive.load();
    out.deadline_missed = deadline.total_count;
    out.liveliness_lost = listener_state_->lost.load();
    out.sample_lost = lost.total_count;
    // Samples Cyclone dropped while deserialising (out-of-range enum, over-long sequence or string)
    // never reach accept(): they are counted from its log, since this reader was created.
    const DeserialisationDrops drops = deserialisation_drops(topic_name_);
    std::lock_guard<std::mutex> lock(mutex_);
    out.received = received_;
    out.rejected = rejected_ + (drops.count - drops_before_);
    out.other_run = other_run_;
    out.last_rejection = last_rejection_;
    if (drops.count > drops_seen_) {
      drops_seen_ = drops.count;
      last_rejection_ = out.last_rejection = std::string(TypeTraits<T>::type_name) + " on " + topic_name_ +
                                             ": dropped by Cyclone DDS while deserialising (an enum out of range or a"
                                             " sequence or string over its bound; Cyclone says: " +
                                             drops.last_reason + ")";
    }
    return out;
  }

  bool wait_for_writers(int count, std::chrono::nanoseconds timeout) override {
    return poll_until([&] { return status().matched_writers >= count; }, timeout);
  }

 private:
  // Converts and validates one sample; a failure is counted with its reason, a sample of another
  // run on its own.
  bool accept(const typename Wire<T>::C& wire, T& out) {
    if (run_id_ != 0 && wire.run_id != run_id_) {
      ++other_run_;
      return false;
    }
    std::string why;
    bool ok = Wire<T>::from_wire(wire, &out, &why) && validate(out, &why);
    if (ok && !options_.vehicle_id.empty() && out.vehicle_id != options_.vehicle_id) {
      why = "vehicle_id: '" + out.vehicle_id + "' is not this reader's vehicle '" + options_.vehicle_id + "'";
      ok = false;
    }
    if (!ok) {
      ++rejected_;
      last_rejection_ = std::string(TypeTraits<T>::type_name) + " on " + topic_name_ + ": " + why;
    }
    return ok;
  }

  std::string writer_guid(dds_instance_handle_t publication) {
    const auto known = writer_guids_.find(publication);
    if (known != writer_guids_.end()) return known->second;
    std::string hex;
    if (dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader_, publication)) {
      hex = guid_hex(endpoint->key);
      dds_builtintopic_free_endpoint(endpoint);
    }
    writer_guids_[publication] = hex;
    return hex;
  }

  std::string topic_name_;
  ReaderOptions options_;
  std::uint64_t run_id_;
  std::unique_ptr<ListenerState> listener_state_;
  dds_entity_t reader_ = 0;
  dds_entity_t waitset_ = 0;
  dds_entity_t condition_ = 0;
  mutable std::mutex mutex_;
  std::uint64_t received_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t other_run_ = 0;
  mutable std::string last_rejection_;
  std::uint64_t drops_before_ = 0;    // Cyclone's deserialisation drops on this topic before this reader
  mutable std::uint64_t drops_seen_;  // ... when status() last looked
  std::map<dds_instance_handle_t, std::string> writer_guids_;
};

template <class T>
struct Tag {
  using type = T;
};

// Calls make(Tag<T>{}) with the struct T of the type id.
template <class Make>
auto dispatch(TypeId type, Make make) -> decltype(make(Tag<PlantState>{})) {
  switch (type) {
    case TypeId::kPlantState:
      return make(Tag<PlantState>{});
    case TypeId::kControlCommand:
      return make(Tag<ControlCommand>{});
    case TypeId::kTargetReference:
      return make(Tag<TargetReference>{});
    case TypeId::kObstacleMap:
      return make(Tag<ObstacleMap>{});
    case TypeId::kNmpcRequest:
      return make(Tag<NmpcRequest>{});
    case TypeId::kNmpcSolution:
      return make(Tag<NmpcSolution>{});
    case TypeId::kGovernorStatus:
      return make(Tag<GovernorStatus>{});
    case TypeId::kSafetyStatus:
      return make(Tag<SafetyStatus>{});
  }
  throw DdsError("Cyclone DDS: unknown topic type id " + std::to_string(static_cast<int>(type)));
}

// The OMG DDS Security properties of the builtin plugins, which Debian installs outside the loader's
// path (FG_CYCLONE_SECURITY_DIR, found by CMake).
void set_security(dds_qos_t* qos, const SecurityFiles& files) {
  const std::string dir = FG_CYCLONE_SECURITY_DIR;
  const auto file = [](const std::string& path) { return "file:" + path; };
  const std::pair<const char*, std::string> properties[] = {
      {"dds.sec.auth.library.path", dir + "/libdds_security_auth.so"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", file(files.identity_ca)},
      {"dds.sec.auth.identity_certificate", file(files.identity_certificate)},
      {"dds.sec.auth.private_key", file(files.private_key)},
      {"dds.sec.access.library.path", dir + "/libdds_security_ac.so"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", file(files.permissions_ca)},
      {"dds.sec.access.governance", file(files.governance)},
      {"dds.sec.access.permissions", file(files.permissions)},
      {"dds.sec.crypto.library.path", dir + "/libdds_security_crypto.so"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& [name, value] : properties) dds_qset_prop(qos, name, value.c_str());
}

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(const ParticipantConfig& config)
      : domain_(config.domain_id, config.config_file), run_id_(config.run_id), secure_(config.security.enabled()) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_entity_name(qos, config.name.c_str());
    const std::string identity = encode_identity(own_identity(config));
    dds_qset_userdata(qos, identity.data(), identity.size());
    if (config.security.enabled()) set_security(qos, config.security);
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(config.domain_id), qos, nullptr);
    dds_delete_qos(qos);
    checked_entity(participant_, "creating a participant on domain " + std::to_string(config.domain_id));
    try {
      discovery_ = std::make_unique<BuiltinDiscovery>(participant_);
    } catch (...) {
      dds_delete(participant_);
      throw;
    }
  }
  ~CycloneParticipant() override {
    discovery_.reset();
    dds_delete(participant_);
  }
  CycloneParticipant(const CycloneParticipant&) = delete;
  CycloneParticipant& operator=(const CycloneParticipant&) = delete;

  Vendor vendor() const override { return Vendor::kCycloneDds; }
  int domain_id() const override { return domain_.domain_id(); }
  // recv, recvUC and dq.user carry the samples; these do not (fsm: DDS Security's handshakes).
  std::vector<std::string> housekeeping_threads() const override {
    if (secure_) return {"gc", "dq.builtins", "tev", "fsm"};
    return {"gc", "dq.builtins", "tev"};
  }

  std::vector<DiscoveredParticipant> discovered_participants(std::chrono::nanoseconds settle) override {
    std::this_thread::sleep_until(created_ + settle);
    return discovery_->participants();
  }
  std::vector<DiscoveredEndpoint> discovered_endpoints(std::chrono::nanoseconds settle) override {
    std::this_thread::sleep_until(created_ + settle);
    return discovery_->endpoints();
  }
  std::string guid_prefix() const override { return discovery_->own_prefix(); }

 protected:
  std::unique_ptr<detail::WriterBackend> make_writer(TypeId type, const std::string& topic, QosProfile profile,
                                                     const QosOptions& options) override {
    const QosPolicy policy = resolve_qos(profile, options);
    return dispatch(type, [&](auto tag) -> std::unique_ptr<detail::WriterBackend> {
      using T = typename decltype(tag)::type;
      return std::make_unique<CycloneWriter<T>>(participant_, topic_of<T>(topic, policy), topic, policy, run_id_);
    });
  }

  std::unique_ptr<detail::ReaderBackend> make_reader(TypeId type, const std::string& topic, QosProfile profile,
                                                     const QosOptions& options,
                                                     const ReaderOptions& reader_options) override {
    const QosPolicy policy = resolve_qos(profile, options);
    return dispatch(type, [&](auto tag) -> std::unique_ptr<detail::ReaderBackend> {
      using T = typename decltype(tag)::type;
      return std::make_unique<CycloneReader<T>>(participant_, topic_of<T>(topic, policy), topic, policy, reader_options,
                                                run_id_);
    });
  }

 private:
  // One topic entity per name; a name already used with another type is an error.
  template <class T>
  dds_entity_t topic_of(const std::string& name, const QosPolicy& policy) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto known = topics_.find(name);
    if (known != topics_.end()) {
      if (known->second.type != TypeTraits<T>::id) {
        throw DdsError("topic " + name + " already has type " + type_name(known->second.type) + ", not " +
                       TypeTraits<T>::type_name);
      }
      return known->second.entity;
    }
    const Qos qos(policy);
    const dds_entity_t entity =
        checked_entity(dds_create_topic(participant_, Wire<T>::descriptor(), name.c_str(), qos.get(), nullptr),
                       "creating topic " + name + " of type " + TypeTraits<T>::type_name);
    topics_[name] = TopicEntry{TypeTraits<T>::id, entity};
    return entity;
  }

  struct TopicEntry {
    TypeId type;
    dds_entity_t entity;
  };

  DomainLease domain_;
  std::uint64_t run_id_;
  bool secure_;  // with DDS Security: its handshake thread is housekeeping too
  const std::chrono::steady_clock::time_point created_ = std::chrono::steady_clock::now();
  dds_entity_t participant_ = 0;
  std::unique_ptr<BuiltinDiscovery> discovery_;
  std::mutex mutex_;
  std::map<std::string, TopicEntry> topics_;
};

}  // namespace
}  // namespace fg::dds::cyclone

namespace fg::dds::detail {

std::unique_ptr<Participant> make_cyclonedds_participant(const ParticipantConfig& config) {
  return std::make_unique<cyclone::CycloneParticipant>(config);
}

}  // namespace fg::dds::detail
