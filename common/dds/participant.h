#pragma once
// The vendor-neutral DDS API of fgnmpc: a participant on one domain with one vendor, typed writers
// and readers of the structs of messages.h, QoS profiles named by intent, waiting with a timeout,
// and status counters. Services and fgctl include only this header (and messages.h); the vendors'
// headers stay inside common/dds/cyclonedds and common/dds/fastdds.
#include "common/dds/messages.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fg::dds {

// Any failure to create or use an entity: bad config file, unknown vendor, vendor error.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Vendor { kCycloneDds, kFastDds };
const char* vendor_name(Vendor vendor);  // "cyclonedds" | "fastdds"
std::optional<Vendor> parse_vendor(std::string_view name);
// The flag value when given, else FG_DDS_VENDOR, else cyclonedds. Throws DdsError naming the bad value.
Vendor resolve_vendor(const std::string& flag_value);

// Intent-named QoS. Every policy is set explicitly and identically for both vendors (qos.h).
enum class QosProfile {
  kState,         // reliable, volatile, keep last 1
  kCommand,       // reliable, volatile, keep last 1, deadline (QosOptions::deadline, default 75 ms)
  kLatched,       // reliable, transient local, keep last 1 (obstacle map, mission target)
  kRequestReply,  // reliable, volatile, keep last 1, automatic liveliness (lease, default 500 ms)
  kStatus,        // best effort, volatile, keep last 1
  kReliableLog,   // reliable, volatile, keep last 64 (safety, recorder feeds)
};
const char* qos_profile_name(QosProfile profile);

struct QosOptions {
  std::optional<std::chrono::nanoseconds> deadline;          // overrides the profile's
  std::optional<std::chrono::nanoseconds> liveliness_lease;  // overrides the profile's
  std::optional<int> history_depth;                          // keep last N
  // A reader that requests neither a deadline nor a liveliness lease (both infinite, which every
  // writer's offer satisfies), for readers that never look at those statuses (fgctl's recorder, the
  // nmpc's requests): Fast DDS restarts a reader's deadline and liveliness timers on every sample
  // it takes in, which wakes its event thread each time. It then reports no deadline missed;
  // Cyclone still reports liveliness by the writer's offered lease (as the DDS spec has it), Fast
  // DDS none. Readers only.
  bool unwatched = false;
};

// DDS Security with the vendors' builtin plugins (authentication PKI-DH, access control by signed
// governance and permissions, AES-GCM-GMAC cryptography): one identity's files, PEM and S/MIME
// signed XML, as `fgctl security` writes them (keystore.h). Empty: no security.
// The DDS Security schemas bound a domain id to 0..230 (Cyclone DDS refuses a governance beyond),
// so a secure participant is refused on 231 and 232.
constexpr int kMaxSecureDomainId = 230;

struct SecurityFiles {
  std::string identity_ca;           // the CA that signed every identity's certificate
  std::string identity_certificate;  // this participant's
  std::string private_key;
  std::string permissions_ca;  // the CA that signed governance and permissions
  std::string governance;      // signed governance.xml: what the domain protects
  std::string permissions;     // signed permissions.xml: what this identity may publish and read
  bool enabled() const { return !identity_certificate.empty(); }
};

struct ParticipantConfig {
  int domain_id = 0;  // 0..232
  Vendor vendor = Vendor::kCycloneDds;
  // A vendor XML file (Cyclone: CycloneDDS config; Fast DDS: profiles XML). Empty: the built-in
  // loopback-only, no-multicast default (deploy/dds/ holds the same as files).
  std::string config_file;
  std::string name = "fgnmpc";
  // The run this participant belongs to (fgctl run draws one per run; 0: none, as for the tools).
  // Non-zero: every writer stamps it on each sample (the message's run_id is overwritten), and
  // every reader drops samples of another run, counted in ReaderStatus::other_run. Sent in USER_DATA.
  std::uint64_t run_id = 0;
  // fgctl run's claim of its domain: when the run began (Unix ns), sent in USER_DATA, so that two
  // runs that meet while each chooses a domain agree which one stays (the earlier claim). 0: none.
  std::int64_t domain_claim_ns = 0;
  SecurityFiles security;
};

// Counters since creation; polled, never reset.
struct WriterStatus {
  int matched_readers = 0;
  std::uint64_t written = 0;
  std::uint64_t deadline_missed = 0;  // offered deadline missed
  std::uint64_t liveliness_lost = 0;
};

struct ReaderStatus {
  int matched_writers = 0;
  int alive_writers = 0;              // liveliness: writers currently alive
  std::uint64_t received = 0;         // samples taken and accepted
  std::uint64_t rejected = 0;         // samples taken and dropped by validation
  std::uint64_t deadline_missed = 0;  // requested deadline missed
  std::uint64_t liveliness_lost = 0;  // times a matched writer went not-alive
  std::uint64_t sample_lost = 0;
  std::uint64_t other_run = 0;  // samples of another run (ParticipantConfig::run_id) dropped
  std::string last_rejection;   // why the last rejected sample was dropped
};

struct SampleInfo {
  std::int64_t source_timestamp_ns = 0;     // the writer's clock
  std::int64_t reception_timestamp_ns = 0;  // this process's system clock at arrival (Fast DDS) or at take (Cyclone)
  std::string writer;                       // writer GUID, hex
};

namespace detail {
class WriterBackend {
 public:
  virtual ~WriterBackend() = default;
  virtual void write(const void* message) = 0;  // a message of the writer's TypeId
  virtual WriterStatus status() const = 0;
  virtual bool wait_for_readers(int count, std::chrono::nanoseconds timeout) = 0;
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;
};
class ReaderBackend {
 public:
  virtual ~ReaderBackend() = default;
  // Takes the next valid sample into *message; invalid ones are counted in status().rejected and
  // skipped. False when nothing valid is left.
  virtual bool take(void* message, SampleInfo* info) = 0;
  virtual bool wait(std::chrono::nanoseconds timeout) = 0;  // true when data may be available
  virtual ReaderStatus status() const = 0;
  virtual bool wait_for_writers(int count, std::chrono::nanoseconds timeout) = 0;
};
}  // namespace detail

template <class T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<detail::WriterBackend> backend) : backend_(std::move(backend)) {}
  void write(const T& message) { backend_->write(&message); }
  WriterStatus status() const { return backend_->status(); }
  bool wait_for_readers(int count, std::chrono::nanoseconds timeout) {
    return backend_->wait_for_readers(count, timeout);
  }
  // Until every matched reliable reader has acknowledged every sample written (true), or timeout
  // (false). Before a writer goes away: what a reader that fell behind has not got yet is still in
  // the writer's history, and goes with it.
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
    return backend_->wait_for_acknowledgments(timeout);
  }

 private:
  std::unique_ptr<detail::WriterBackend> backend_;
};

template <class T>
class Reader {
 public:
  explicit Reader(std::unique_ptr<detail::ReaderBackend> backend) : backend_(std::move(backend)) {}
  bool take(T& message, SampleInfo* info = nullptr) { return backend_->take(&message, info); }
  // Waits until data may be available or the timeout passes.
  bool wait(std::chrono::nanoseconds timeout) { return backend_->wait(timeout); }
  // wait() then take(): the next valid sample within the timeout.
  bool take_within(T& message, std::chrono::nanoseconds timeout, SampleInfo* info = nullptr) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (take(message, info)) return true;
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      wait(left);
    }
  }
  ReaderStatus status() const { return backend_->status(); }
  bool wait_for_writers(int count, std::chrono::nanoseconds timeout) {
    return backend_->wait_for_writers(count, timeout);
  }

 private:
  std::unique_ptr<detail::ReaderBackend> backend_;
};

// What every fgnmpc participant says of itself in its USER_DATA:
// "fgnmpc host=NAME pid=N run=HEX claim=NS vendor=NAME" (run and claim 0 when it has none). The
// vendor is said because DDS Security derives the GUID prefix from the identity's certificate, so
// the prefix's vendor id no longer tells.
struct ParticipantIdentity {
  std::string host;
  int process_id = 0;
  std::uint64_t run_id = 0;
  std::int64_t domain_claim_ns = 0;
  std::string vendor;  // vendor_name(); empty when not said
};
std::string encode_identity(const ParticipantIdentity& identity);
// A run id as 16 hex digits, and back (empty: not 1..16 hex digits).
std::string run_id_text(std::uint64_t run_id);
std::optional<std::uint64_t> parse_run_id(std::string_view text);
// The identity of this process with the config's run and claim.
ParticipantIdentity own_identity(const ParticipantConfig& config);
// Empty when the bytes are not an fgnmpc identity.
std::optional<ParticipantIdentity> parse_identity(const std::string& user_data);

// What built-in discovery (SPDP/SEDP) knows of the domain's other participants and their endpoints,
// whichever vendor they use. The vendor is the RTPS vendor id in the first two bytes of the GUID
// prefix (Cyclone DDS 0x0110, Fast DDS 0x010f). identity is the USER_DATA every fgnmpc participant
// sends; other participants have none.
struct DiscoveredParticipant {
  std::string guid_prefix;  // 24 hex digits
  std::string name;         // ENTITY_NAME (ParticipantConfig::name), empty when not sent
  std::string vendor;       // "cyclonedds", "fastdds", else "vendor 0xNNNN"
  std::optional<ParticipantIdentity> identity;
};

struct DiscoveredEndpoint {
  std::string topic;
  std::string type_name;
  bool is_writer = false;
  std::string guid;  // 32 hex digits
  std::string participant_guid_prefix;
  std::string participant_name;  // empty when its participant is not (yet) known
  std::string vendor;
};

// The vendor name of an RTPS vendor id (the GUID prefix's first two bytes).
std::string rtps_vendor_name(std::uint8_t high, std::uint8_t low);

struct ReaderOptions {
  ReaderOptions() = default;
  ReaderOptions(std::string vehicle, std::function<void()> on_data = {})  // {vehicle_id} or {vehicle_id, callback}
      : vehicle_id(std::move(vehicle)), on_data_available(std::move(on_data)) {}

  std::string vehicle_id;  // non-empty: samples of another vehicle are rejected and counted
  // Called when samples arrive (DATA_AVAILABLE) on the thread that delivers them: the vendor's
  // receive thread for another process's writer, the writing thread for one of this process; from
  // the reader's creation until its destruction returns. A service that takes, works and writes
  // there saves the hand-over to a thread of its own (on this machine a round trip answered so is
  // several times faster at 50 Hz: docs/RESULTS.md, ddsperf's listener against its waitset). It
  // must not throw, and must not wait for other input of its participant: that thread may be the
  // one to deliver it.
  std::function<void()> on_data_available;
};

class Participant {
 public:
  // Throws DdsError (bad config file, domain id out of range, vendor failure).
  static std::unique_ptr<Participant> create(const ParticipantConfig& config);
  virtual ~Participant() = default;
  virtual Vendor vendor() const = 0;
  virtual int domain_id() const = 0;

  // The other participants of the domain and their endpoints (this participant's own are left
  // out), as discovery knows them once this participant has existed for at least `settle`: on
  // loopback a system is found within a few hundred milliseconds, across vendors within ~2 s.
  virtual std::vector<DiscoveredParticipant> discovered_participants(std::chrono::nanoseconds settle) = 0;
  virtual std::vector<DiscoveredEndpoint> discovered_endpoints(std::chrono::nanoseconds settle) = 0;
  // This participant's GUID prefix (24 hex digits), as DiscoveredParticipant::guid_prefix and the
  // first 24 digits of SampleInfo::writer name it.
  virtual std::string guid_prefix() const = 0;

  // The names (/proc/self/task/*/comm) of the vendor's threads that keep the domain rather than
  // carry samples: discovery, leases, garbage collection, heartbeats and retransmits. A service of
  // the real-time loop keeps them out of SCHED_FIFO, where a burst of their work would hold the
  // loop's own threads off the CPU (35 ms of it after a peer was killed). Empty when the
  // vendor names none of its threads (Fast DDS 2.9).
  virtual std::vector<std::string> housekeeping_threads() const { return {}; }

  template <class T>
  std::unique_ptr<Writer<T>> writer(const std::string& topic, QosProfile profile, const QosOptions& options = {}) {
    if (options.unwatched) throw DdsError("QoS option unwatched is for readers only, not the writer of " + topic);
    return std::make_unique<Writer<T>>(make_writer(TypeTraits<T>::id, topic, profile, options));
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader(const std::string& topic, QosProfile profile, const QosOptions& options = {},
                                    const ReaderOptions& reader_options = {}) {
    return std::make_unique<Reader<T>>(make_reader(TypeTraits<T>::id, topic, profile, options, reader_options));
  }

 protected:
  virtual std::unique_ptr<detail::WriterBackend> make_writer(TypeId type, const std::string& topic, QosProfile profile,
                                                             const QosOptions& options) = 0;
  virtual std::unique_ptr<detail::ReaderBackend> make_reader(TypeId type, const std::string& topic, QosProfile profile,
                                                             const QosOptions& options,
                                                             const ReaderOptions& reader_options) = 0;
};

}  // namespace fg::dds
