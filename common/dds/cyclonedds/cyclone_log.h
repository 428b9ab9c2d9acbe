#pragma once
// Cyclone DDS's log, read by this process. Cyclone reports two things only through its log: why it
// refused a configuration, and that it dropped a received sample while deserialising it (an enum
// value out of range, a sequence or string over its bound: the sample never reaches a reader, so
// the reader cannot count it). One process-wide sink, installed on first use, keeps printing every
// message to stderr as Cyclone's default sink does, hands them to an active LogCapture, and counts
// the dropped samples per topic for the readers' ReaderStatus::rejected.
#include <cstdint>
#include <string>

namespace fg::dds::cyclone {

// Collects the log messages of this process while it lives (one at a time: domain creation holds it
// under its registry mutex).
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  std::string text() const;  // the messages so far, "; "-separated
};

struct DeserialisationDrops {
  std::uint64_t count = 0;
  std::string last_reason;  // Cyclone's words for the last one
};

// Samples of `topic` Cyclone dropped while deserialising them, in this process, since it started.
DeserialisationDrops deserialisation_drops(const std::string& topic);

// Installs the sink (idempotent); the backend calls it before creating its first domain.
void install_log_sink();

// The parse of one log message, exposed for tests: true and topic/reason filled in when `message`
// is Cyclone's "deserialization <topic>/<type> failed (<reason>)" warning.
bool parse_deserialisation_failure(const std::string& message, std::string* topic, std::string* reason);

}  // namespace fg::dds::cyclone
