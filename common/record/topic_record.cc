#include "common/record/topic_record.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <utility>
#include <vector>

namespace fg::record {
namespace {

// The record enums are the IDL's, value for value.
static_assert(CommandSource_ARRAYSIZE == dds::kCommandSourceCount);
static_assert(SOURCE_FAILSAFE == static_cast<int>(dds::CommandSource::kFailsafe));
static_assert(Decision_ARRAYSIZE == dds::kDecisionCount);
static_assert(DECISION_UNGOVERNED == static_cast<int>(dds::Decision::kUngoverned));
static_assert(SolverStatus_ARRAYSIZE == dds::kSolverStatusCount);
static_assert(SOLVER_REJECTED == static_cast<int>(dds::SolverStatus::kRejected));
static_assert(ShapeKind_ARRAYSIZE == dds::kShapeKindCount);
static_assert(SHAPE_CONVEX_POLYTOPE == static_cast<int>(dds::ShapeKind::kConvexPolytope));

using google::protobuf::RepeatedField;

void copy_vector(const std::vector<double>& in, RepeatedField<double>* out) { out->Assign(in.begin(), in.end()); }

void copy_vector(const RepeatedField<double>& in, std::vector<double>* out) { out->assign(in.begin(), in.end()); }

template <std::size_t N>
void copy_array(const std::array<double, N>& in, RepeatedField<double>* out) {
  out->Assign(in.begin(), in.end());
}

template <std::size_t N>
void copy_array(const RepeatedField<double>& in, std::array<double, N>* out, const char* field) {
  if (static_cast<std::size_t>(in.size()) != N) {
    throw RecordError(std::string(field) + " has " + std::to_string(in.size()) + " values, expected " +
                      std::to_string(N));
  }
  std::copy(in.begin(), in.end(), out->begin());
}

template <class Enum>
Enum enum_from(int value, std::int32_t count, const char* field) {
  if (value < 0 || value >= count) {
    throw RecordError(std::string(field) + " = " + std::to_string(value) + " is not a known value");
  }
  return static_cast<Enum>(value);
}

void to_proto(const dds::Obstacle& in, Obstacle* out) {
  out->set_id(in.id);
  out->set_kind(static_cast<ShapeKind>(in.kind));
  copy_array(in.center, out->mutable_center());
  out->set_radius(in.radius);
  copy_array(in.extent, out->mutable_extent());
  copy_array(in.orientation, out->mutable_orientation());
  out->mutable_vertices()->Reserve(static_cast<int>(in.vertices.size()));
  for (const auto& vertex : in.vertices) copy_array(vertex, out->add_vertices()->mutable_p());
}

void from_proto(const Obstacle& in, dds::Obstacle* out) {
  out->id = in.id();
  out->kind = enum_from<dds::ShapeKind>(in.kind(), dds::kShapeKindCount, "Obstacle.kind");
  copy_array(in.center(), &out->center, "Obstacle.center");
  out->radius = in.radius();
  copy_array(in.extent(), &out->extent, "Obstacle.extent");
  copy_array(in.orientation(), &out->orientation, "Obstacle.orientation");
  out->vertices.resize(static_cast<std::size_t>(in.vertices_size()));
  for (int i = 0; i < in.vertices_size(); ++i) {
    copy_array(in.vertices(i).p(), &out->vertices[static_cast<std::size_t>(i)], "Obstacle.vertices.p");
  }
}

void to_proto(const dds::DsmParts& in, DsmParts* out) {
  out->set_value(in.value);
  out->set_trajectory(in.trajectory);
  out->set_terminal_energy(in.terminal_energy);
  out->set_obstacles(in.obstacles);
  copy_vector(in.inputs, out->mutable_inputs());
  copy_vector(in.states, out->mutable_states());
  out->set_energy(in.energy);
  out->set_energy_max(in.energy_max);
  out->set_critical_step(in.critical_step);
}

void from_proto(const DsmParts& in, dds::DsmParts* out) {
  out->value = in.value();
  out->trajectory = in.trajectory();
  out->terminal_energy = in.terminal_energy();
  out->obstacles = in.obstacles();
  copy_vector(in.inputs(), &out->inputs);
  copy_vector(in.states(), &out->states);
  out->energy = in.energy();
  out->energy_max = in.energy_max();
  out->critical_step = in.critical_step();
}

const char* payload_type_name(Sample::PayloadCase payload) {
  switch (payload) {
    case Sample::kPlantState:
      return dds::TypeTraits<dds::PlantState>::type_name;
    case Sample::kControlCommand:
      return dds::TypeTraits<dds::ControlCommand>::type_name;
    case Sample::kTargetReference:
      return dds::TypeTraits<dds::TargetReference>::type_name;
    case Sample::kObstacleMap:
      return dds::TypeTraits<dds::ObstacleMap>::type_name;
    case Sample::kNmpcRequest:
      return dds::TypeTraits<dds::NmpcRequest>::type_name;
    case Sample::kNmpcSolution:
      return dds::TypeTraits<dds::NmpcSolution>::type_name;
    case Sample::kGovernorStatus:
      return dds::TypeTraits<dds::GovernorStatus>::type_name;
    case Sample::kSafetyStatus:
      return dds::TypeTraits<dds::SafetyStatus>::type_name;
    case Sample::PAYLOAD_NOT_SET:
      break;
  }
  return nullptr;
}

std::string json_of(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) throw RecordError("cannot print " + message.GetTypeName() + " as JSON: " + status.ToString());
  return json;
}

// An entry: varint length, then the bytes.
std::string framed(const google::protobuf::MessageLite& message) {
  std::string bytes;
  const std::string body = message.SerializeAsString();
  for (std::uint64_t n = body.size();; n >>= 7) {
    if (n < 0x80) {
      bytes.push_back(static_cast<char>(n));
      break;
    }
    bytes.push_back(static_cast<char>((n & 0x7f) | 0x80));
  }
  return bytes + body;
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

void to_proto(const dds::PlantState& in, PlantState* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  out->set_sim_time_s(in.sim_time_s);
  copy_vector(in.x, out->mutable_x());
  copy_vector(in.u_applied, out->mutable_u_applied());
}

void to_proto(const dds::ControlCommand& in, ControlCommand* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  copy_vector(in.u, out->mutable_u());
  copy_array(in.v, out->mutable_v());
  out->set_source(static_cast<CommandSource>(in.source));
  copy_vector(in.backup_states, out->mutable_backup_states());
  copy_vector(in.backup_inputs, out->mutable_backup_inputs());
}

void to_proto(const dds::TargetReference& in, TargetReference* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  copy_array(in.r, out->mutable_r());
  out->set_requested_at_s(in.requested_at_s);
}

void to_proto(const dds::ObstacleMap& in, ObstacleMap* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_version(in.version);
  out->set_vehicle_radius(in.vehicle_radius);
  out->mutable_obstacles()->Reserve(static_cast<int>(in.obstacles.size()));
  for (const auto& obstacle : in.obstacles) to_proto(obstacle, out->add_obstacles());
  out->set_sensing_radius(in.sensing_radius);
  copy_array(in.sensed_at, out->mutable_sensed_at());
}

void to_proto(const dds::NmpcRequest& in, NmpcRequest* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  out->set_map_version(in.map_version);
  out->set_horizon(in.horizon);
  out->set_state_dim(in.state_dim);
  out->set_input_dim(in.input_dim);
  copy_vector(in.x, out->mutable_x());
  copy_array(in.v, out->mutable_v());
  copy_vector(in.warm_states, out->mutable_warm_states());
  copy_vector(in.warm_inputs, out->mutable_warm_inputs());
  out->set_deadline_s(in.deadline_s);
}

void to_proto(const dds::NmpcSolution& in, NmpcSolution* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  out->set_status(static_cast<SolverStatus>(in.status));
  out->set_solved(in.solved);
  out->set_reason(in.reason);
  out->set_map_version(in.map_version);
  out->set_horizon(in.horizon);
  out->set_state_dim(in.state_dim);
  out->set_input_dim(in.input_dim);
  out->set_sqp_iterations(in.sqp_iterations);
  out->set_qp_iterations(in.qp_iterations);
  out->set_solve_time_s(in.solve_time_s);
  out->set_kkt_residual(in.kkt_residual);
  copy_vector(in.states, out->mutable_states());
  copy_vector(in.inputs, out->mutable_inputs());
}

void to_proto(const dds::GovernorStatus& in, GovernorStatus* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  copy_array(in.v, out->mutable_v());
  copy_array(in.r, out->mutable_r());
  out->set_kappa(in.kappa);
  to_proto(in.dsm, out->mutable_dsm());
  to_proto(in.dsm_candidate, out->mutable_dsm_candidate());
  out->set_candidate_evaluated(in.candidate_evaluated);
  out->set_decision(static_cast<Decision>(in.decision));
  out->set_reason(in.reason);
  out->set_source(static_cast<CommandSource>(in.source));
  out->set_static_iterations(in.static_iterations);
  out->set_sqp_iterations(in.sqp_iterations);
  out->set_governor_time_s(in.governor_time_s);
  out->set_nmpc_time_s(in.nmpc_time_s);
  out->set_transport_time_s(in.transport_time_s);
  out->set_total_time_s(in.total_time_s);
}

void to_proto(const dds::SafetyStatus& in, SafetyStatus* out) {
  out->set_vehicle_id(in.vehicle_id);
  out->set_run_id(in.run_id);
  out->set_seq(in.seq);
  out->set_sim_time_s(in.sim_time_s);
  out->set_min_clearance_m(in.min_clearance_m);
  out->set_nearest_obstacle(in.nearest_obstacle);
  out->set_clearance_violated(in.clearance_violated);
  out->set_state_bound_violated(in.state_bound_violated);
  out->set_input_bound_violated(in.input_bound_violated);
}

void from_proto(const PlantState& in, dds::PlantState* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->sim_time_s = in.sim_time_s();
  copy_vector(in.x(), &out->x);
  copy_vector(in.u_applied(), &out->u_applied);
}

void from_proto(const ControlCommand& in, dds::ControlCommand* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  copy_vector(in.u(), &out->u);
  copy_array(in.v(), &out->v, "ControlCommand.v");
  out->source = enum_from<dds::CommandSource>(in.source(), dds::kCommandSourceCount, "ControlCommand.source");
  copy_vector(in.backup_states(), &out->backup_states);
  copy_vector(in.backup_inputs(), &out->backup_inputs);
}

void from_proto(const TargetReference& in, dds::TargetReference* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  copy_array(in.r(), &out->r, "TargetReference.r");
  out->requested_at_s = in.requested_at_s();
}

void from_proto(const ObstacleMap& in, dds::ObstacleMap* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->version = in.version();
  out->vehicle_radius = in.vehicle_radius();
  out->obstacles.resize(static_cast<std::size_t>(in.obstacles_size()));
  for (int i = 0; i < in.obstacles_size(); ++i) {
    from_proto(in.obstacles(i), &out->obstacles[static_cast<std::size_t>(i)]);
  }
  out->sensing_radius = in.sensing_radius();
  if (in.sensed_at_size() > 0)
    copy_array(in.sensed_at(), &out->sensed_at, "ObstacleMap.sensed_at");  // older records have none
}

void from_proto(const NmpcRequest& in, dds::NmpcRequest* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->map_version = in.map_version();
  out->horizon = in.horizon();
  out->state_dim = in.state_dim();
  out->input_dim = in.input_dim();
  copy_vector(in.x(), &out->x);
  copy_array(in.v(), &out->v, "NmpcRequest.v");
  copy_vector(in.warm_states(), &out->warm_states);
  copy_vector(in.warm_inputs(), &out->warm_inputs);
  out->deadline_s = in.deadline_s();
}

void from_proto(const NmpcSolution& in, dds::NmpcSolution* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->status = enum_from<dds::SolverStatus>(in.status(), dds::kSolverStatusCount, "NmpcSolution.status");
  out->solved = in.solved();
  out->reason = in.reason();
  out->map_version = in.map_version();
  out->horizon = in.horizon();
  out->state_dim = in.state_dim();
  out->input_dim = in.input_dim();
  out->sqp_iterations = in.sqp_iterations();
  out->qp_iterations = in.qp_iterations();
  out->solve_time_s = in.solve_time_s();
  out->kkt_residual = in.kkt_residual();
  copy_vector(in.states(), &out->states);
  copy_vector(in.inputs(), &out->inputs);
}

void from_proto(const GovernorStatus& in, dds::GovernorStatus* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  copy_array(in.v(), &out->v, "GovernorStatus.v");
  copy_array(in.r(), &out->r, "GovernorStatus.r");
  out->kappa = in.kappa();
  from_proto(in.dsm(), &out->dsm);
  from_proto(in.dsm_candidate(), &out->dsm_candidate);
  out->candidate_evaluated = in.candidate_evaluated();
  out->decision = enum_from<dds::Decision>(in.decision(), dds::kDecisionCount, "GovernorStatus.decision");
  out->reason = in.reason();
  out->source = enum_from<dds::CommandSource>(in.source(), dds::kCommandSourceCount, "GovernorStatus.source");
  out->static_iterations = in.static_iterations();
  out->sqp_iterations = in.sqp_iterations();
  out->governor_time_s = in.governor_time_s();
  out->nmpc_time_s = in.nmpc_time_s();
  out->transport_time_s = in.transport_time_s();
  out->total_time_s = in.total_time_s();
}

void from_proto(const SafetyStatus& in, dds::SafetyStatus* out) {
  out->vehicle_id = in.vehicle_id();
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->sim_time_s = in.sim_time_s();
  out->min_clearance_m = in.min_clearance_m();
  out->nearest_obstacle = in.nearest_obstacle();
  out->clearance_violated = in.clearance_violated();
  out->state_bound_violated = in.state_bound_violated();
  out->input_bound_violated = in.input_bound_violated();
}

#define FG_RECORD_SET_PAYLOAD(Type, field)                        \
  void set_payload(const dds::Type& message, Sample* sample) {    \
    sample->set_type_name(dds::TypeTraits<dds::Type>::type_name); \
    to_proto(message, sample->mutable_##field());                 \
  }
FG_RECORD_SET_PAYLOAD(PlantState, plant_state)
FG_RECORD_SET_PAYLOAD(ControlCommand, control_command)
FG_RECORD_SET_PAYLOAD(TargetReference, target_reference)
FG_RECORD_SET_PAYLOAD(ObstacleMap, obstacle_map)
FG_RECORD_SET_PAYLOAD(NmpcRequest, nmpc_request)
FG_RECORD_SET_PAYLOAD(NmpcSolution, nmpc_solution)
FG_RECORD_SET_PAYLOAD(GovernorStatus, governor_status)
FG_RECORD_SET_PAYLOAD(SafetyStatus, safety_status)
#undef FG_RECORD_SET_PAYLOAD

dds::TypeId payload_type(const Sample& sample) {
  switch (sample.payload_case()) {
    case Sample::kPlantState:
      return dds::TypeId::kPlantState;
    case Sample::kControlCommand:
      return dds::TypeId::kControlCommand;
    case Sample::kTargetReference:
      return dds::TypeId::kTargetReference;
    case Sample::kObstacleMap:
      return dds::TypeId::kObstacleMap;
    case Sample::kNmpcRequest:
      return dds::TypeId::kNmpcRequest;
    case Sample::kNmpcSolution:
      return dds::TypeId::kNmpcSolution;
    case Sample::kGovernorStatus:
      return dds::TypeId::kGovernorStatus;
    case Sample::kSafetyStatus:
      return dds::TypeId::kSafetyStatus;
    case Sample::PAYLOAD_NOT_SET:
      break;
  }
  throw RecordError("sample on topic '" + sample.topic() + "' has no payload");
}

void check_sample(const Sample& sample) {
  if (sample.topic().empty()) throw RecordError("sample without a topic");
  const char* expected = payload_type_name(sample.payload_case());
  if (expected == nullptr) throw RecordError("sample on topic '" + sample.topic() + "' has no payload");
  if (sample.type_name() != expected) {
    throw RecordError("sample on topic '" + sample.topic() + "' has type_name '" + sample.type_name() + "' but a " +
                      expected + " payload");
  }
}

std::string to_json(const Sample& sample) { return json_of(sample); }

std::string to_json(const RecordHeader& header) { return json_of(header); }

std::string to_line(const Sample& sample) {
  const std::int64_t ns = sample.receive_time_ns();
  const bool negative = ns < 0;
  const auto magnitude = negative ? 0ull - static_cast<unsigned long long>(ns) : static_cast<unsigned long long>(ns);
  char time[40];
  std::snprintf(time, sizeof time, "%s%llu.%09llu", negative ? "-" : "", magnitude / 1000000000ull,
                magnitude % 1000000000ull);

  std::string payload;
  const auto* reflection = sample.GetReflection();
  const auto* field = reflection->GetOneofFieldDescriptor(sample, Sample::descriptor()->FindOneofByName("payload"));
  if (field != nullptr) {
    google::protobuf::TextFormat::Printer printer;
    printer.SetSingleLineMode(true);
    printer.PrintToString(reflection->GetMessage(sample, field), &payload);
    while (!payload.empty() && payload.back() == ' ') payload.pop_back();
  }
  return std::string(time) + " " + sample.topic() + " [" + sample.writer() + "] " + payload;
}

RecordWriter::RecordWriter(const std::string& path, RecordHeader header) : path_(path), header_(std::move(header)) {
  header_.set_format_version(kRecordFormatVersion);
  if (header_.created_unix_ns() == 0) {
    header_.set_created_unix_ns(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count());
  }
  if (header_.fgnmpc_version().empty()) header_.set_fgnmpc_version(FGNMPC_VERSION);

  std::lock_guard<std::mutex> lock(mutex_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RecordError("cannot create record " + path_ + ": " + errno_text());
  write_entry(std::string(kRecordMagic) + framed(header_));
}

RecordWriter::~RecordWriter() {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    close_locked();
  } catch (const RecordError&) {
    // A destructor cannot report it; close() does, for a caller that wants to know.
  }
}

void RecordWriter::append(const Sample& sample) {
  check_sample(sample);
  const std::string bytes = framed(sample);
  std::lock_guard<std::mutex> lock(mutex_);
  write_entry(bytes);
  ++counts_[sample.topic()];
  ++total_;
}

void RecordWriter::write_entry(const std::string& bytes) {
  if (fd_ < 0) throw RecordError("record " + path_ + " is closed");
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      // The file stays readable: a partial entry at its end reads as a truncated last entry.
      const std::string reason = errno_text();
      ::close(fd_);
      fd_ = -1;
      throw RecordError("cannot write record " + path_ + ": " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
}

void RecordWriter::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ < 0) throw RecordError("record " + path_ + " is closed");
  if (::fsync(fd_) != 0) throw RecordError("cannot sync record " + path_ + ": " + errno_text());
}

void RecordWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  close_locked();
}

void RecordWriter::close_locked() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  const bool synced = ::fsync(fd) == 0;
  const std::string sync_error = synced ? "" : errno_text();
  if (::close(fd) != 0) throw RecordError("cannot close record " + path_ + ": " + errno_text());
  if (!synced) throw RecordError("cannot sync record " + path_ + ": " + sync_error);
}

std::map<std::string, std::uint64_t> RecordWriter::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

std::uint64_t RecordWriter::total() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

RecordReader::RecordReader(const std::string& path) : path_(path) {
  errno = 0;
  in_.open(path_, std::ios::binary);
  if (!in_) throw RecordError("cannot open record " + path_ + ": " + (errno != 0 ? errno_text() : "open failed"));

  std::string magic(kRecordMagic.size(), '\0');
  in_.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (static_cast<std::size_t>(in_.gcount()) != magic.size() || magic != kRecordMagic) {
    throw RecordError(path_ + " is not an fgnmpc record (it does not start with \"fgnmpc-record\\n\")");
  }
  offset_ = magic.size();

  std::string bytes;
  std::uint64_t entry_offset = 0;
  if (read_entry(&bytes, &entry_offset) != EntryResult::kEntry) {
    throw RecordError("record " + path_ + " has no complete header (the file ends at byte " + std::to_string(offset_) +
                      ")");
  }
  if (!header_.ParseFromString(bytes)) fail_corrupt(entry_offset, "the header does not parse");
  if (header_.format_version() != kRecordFormatVersion) {
    throw RecordError("record " + path_ + " has format version " + std::to_string(header_.format_version()) +
                      "; this build reads version " + std::to_string(kRecordFormatVersion));
  }
}

bool RecordReader::next(Sample* sample) {
  if (!error_.empty()) throw RecordError(error_);
  if (done_) return false;
  std::string bytes;
  std::uint64_t entry_offset = 0;
  const EntryResult result = read_entry(&bytes, &entry_offset);
  if (result != EntryResult::kEntry) {
    done_ = true;
    return false;
  }
  if (!sample->ParseFromString(bytes)) fail_corrupt(entry_offset, "the sample does not parse");
  try {
    check_sample(*sample);
  } catch (const RecordError& error) {
    fail_corrupt(entry_offset, error.what());
  }
  ++samples_read_;
  return true;
}

RecordReader::EntryResult RecordReader::read_entry(std::string* bytes, std::uint64_t* entry_offset) {
  *entry_offset = offset_;
  std::uint64_t length = 0;
  std::uint64_t prefix_bytes = 0;
  for (int shift = 0;; shift += 7) {
    const int c = in_.get();
    if (c == std::char_traits<char>::eof()) {
      if (in_.bad()) throw RecordError("cannot read record " + path_ + " at byte offset " + std::to_string(offset_));
      if (prefix_bytes == 0) return EntryResult::kEnd;
      truncated_bytes_ = prefix_bytes;
      return EntryResult::kTruncated;
    }
    ++prefix_bytes;
    ++offset_;
    const auto byte = static_cast<std::uint64_t>(c);
    if (shift == 63 && (byte & 0x7e) != 0) fail_corrupt(*entry_offset, "the length prefix overflows 64 bits");
    length |= (byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) break;
    if (shift == 63) fail_corrupt(*entry_offset, "the length prefix is longer than 10 bytes");
  }
  if (length > kMaxEntryBytes) {
    fail_corrupt(*entry_offset, "length " + std::to_string(length) + " exceeds the limit of " +
                                    std::to_string(kMaxEntryBytes) + " bytes");
  }
  bytes->resize(length);
  in_.read(bytes->data(), static_cast<std::streamsize>(length));
  const auto got = static_cast<std::uint64_t>(in_.gcount());
  offset_ += got;
  if (got < length) {
    if (in_.bad()) throw RecordError("cannot read record " + path_ + " at byte offset " + std::to_string(offset_));
    truncated_bytes_ = prefix_bytes + got;
    return EntryResult::kTruncated;
  }
  return EntryResult::kEntry;
}

void RecordReader::fail_corrupt(std::uint64_t entry_offset, const std::string& what) {
  error_ = "record " + path_ + ": corrupt entry at byte offset " + std::to_string(entry_offset) + ": " + what;
  throw RecordError(error_);
}

}  // namespace fg::record
