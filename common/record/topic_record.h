#pragma once
// Record files of DDS samples (idl/record.proto), written by `fgctl record` and read by
// `fgctl report`. Layout:
//
//   "fgnmpc-record\n"                    magic, 14 bytes
//   varint length, RecordHeader bytes    the run
//   varint length, Sample bytes          one entry per received sample, until the end of the file
//
// Every entry goes to the kernel with one write(2) as it is appended, so a process that is killed
// loses nothing it appended; at worst the entry being written is cut short, and the reader reports
// that truncated last entry instead of failing.
#include "common/dds/messages.h"
#include "idl/record.pb.h"

#include <cstdint>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fg::record {

// A record that cannot be written or read: the message names the file (and the byte offset of a
// corrupt entry).
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kRecordMagic = "fgnmpc-record\n";
inline constexpr std::uint32_t kRecordFormatVersion = 1;
inline constexpr std::uint64_t kMaxEntryBytes = 64ull << 20;  // far above the largest bounded sample

// Exact conversions between the DDS structs and their record messages (doubles bit for bit).
// from_proto throws RecordError when a fixed array has the wrong length or an enum is out of range.
void to_proto(const dds::PlantState& in, PlantState* out);
void to_proto(const dds::ControlCommand& in, ControlCommand* out);
void to_proto(const dds::TargetReference& in, TargetReference* out);
void to_proto(const dds::ObstacleMap& in, ObstacleMap* out);
void to_proto(const dds::NmpcRequest& in, NmpcRequest* out);
void to_proto(const dds::NmpcSolution& in, NmpcSolution* out);
void to_proto(const dds::GovernorStatus& in, GovernorStatus* out);
void to_proto(const dds::SafetyStatus& in, SafetyStatus* out);

void from_proto(const PlantState& in, dds::PlantState* out);
void from_proto(const ControlCommand& in, dds::ControlCommand* out);
void from_proto(const TargetReference& in, dds::TargetReference* out);
void from_proto(const ObstacleMap& in, dds::ObstacleMap* out);
void from_proto(const NmpcRequest& in, dds::NmpcRequest* out);
void from_proto(const NmpcSolution& in, dds::NmpcSolution* out);
void from_proto(const GovernorStatus& in, dds::GovernorStatus* out);
void from_proto(const SafetyStatus& in, dds::SafetyStatus* out);

// Sets the sample's payload to `message` and its type_name to the IDL type name.
void set_payload(const dds::PlantState& message, Sample* sample);
void set_payload(const dds::ControlCommand& message, Sample* sample);
void set_payload(const dds::TargetReference& message, Sample* sample);
void set_payload(const dds::ObstacleMap& message, Sample* sample);
void set_payload(const dds::NmpcRequest& message, Sample* sample);
void set_payload(const dds::NmpcSolution& message, Sample* sample);
void set_payload(const dds::GovernorStatus& message, Sample* sample);
void set_payload(const dds::SafetyStatus& message, Sample* sample);

template <class T>
Sample make_sample(const T& message, const std::string& topic, std::int64_t receive_time_ns,
                   std::int64_t source_time_ns, const std::string& writer) {
  Sample sample;
  sample.set_topic(topic);
  sample.set_receive_time_ns(receive_time_ns);
  sample.set_source_time_ns(source_time_ns);
  sample.set_writer(writer);
  set_payload(message, &sample);
  return sample;
}

// The type of the sample's payload; throws RecordError when it has none.
dds::TypeId payload_type(const Sample& sample);

// Throws RecordError unless the sample has a topic and a payload, and type_name names that payload.
void check_sample(const Sample& sample);

// One line of JSON with the proto field names and every field, defaults included (int64 and
// uint64 values are JSON strings, as proto3's JSON mapping has them).
std::string to_json(const Sample& sample);
std::string to_json(const RecordHeader& header);

// One human-readable line: receive time [s], topic, writer, then the payload in text format.
std::string to_line(const Sample& sample);

// Writes a record file; appends are safe from several threads.
class RecordWriter {
 public:
  // Creates (or truncates) path and writes the magic and the header. format_version is always set;
  // created_unix_ns and fgnmpc_version are filled in when left empty.
  RecordWriter(const std::string& path, RecordHeader header);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  template <class T>
  void append(const T& message, const std::string& topic, std::int64_t receive_time_ns, std::int64_t source_time_ns,
              const std::string& writer) {
    append(make_sample(message, topic, receive_time_ns, source_time_ns, writer));
  }
  void append(const Sample& sample);

  void flush();  // fsync: everything appended so far is on the disk
  void close();  // fsync and close; later appends throw

  const std::string& path() const { return path_; }
  const RecordHeader& header() const { return header_; }
  std::map<std::string, std::uint64_t> counts() const;  // samples appended, per topic
  std::uint64_t total() const;

 private:
  void write_entry(const std::string& bytes);  // callers hold mutex_
  void close_locked();

  std::string path_;
  RecordHeader header_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counts_;
  std::uint64_t total_ = 0;
};

// Reads a record file written by RecordWriter.
class RecordReader {
 public:
  // Opens path, checks the magic and the format version and reads the header.
  explicit RecordReader(const std::string& path);

  const RecordHeader& header() const { return header_; }

  // The next sample; false at the end of the file, or at a truncated last entry (see truncated()).
  // Throws RecordError naming the file and byte offset of a corrupt entry, then again on every call.
  bool next(Sample* sample);

  bool truncated() const { return truncated_bytes_ > 0; }
  std::uint64_t truncated_bytes() const { return truncated_bytes_; }  // the cut-short entry's bytes
  std::uint64_t samples_read() const { return samples_read_; }
  const std::string& path() const { return path_; }

 private:
  enum class EntryResult { kEntry, kEnd, kTruncated };
  EntryResult read_entry(std::string* bytes, std::uint64_t* entry_offset);
  [[noreturn]] void fail_corrupt(std::uint64_t entry_offset, const std::string& what);

  std::string path_;
  std::ifstream in_;
  std::uint64_t offset_ = 0;  // bytes consumed so far
  RecordHeader header_;
  std::uint64_t truncated_bytes_ = 0;
  std::uint64_t samples_read_ = 0;
  bool done_ = false;
  std::string error_;  // the corrupt entry met, if any
};

}  // namespace fg::record
