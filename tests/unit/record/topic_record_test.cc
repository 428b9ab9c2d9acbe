// Record files (common/record/topic_record.h): exact round trips of every topic type and of the
// header, and the reader's answers to truncated, corrupt, missing and foreign files.
#include "common/record/topic_record.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

namespace fg::record {
namespace {

namespace fs = std::filesystem;
using google::protobuf::Message;
using google::protobuf::util::MessageDifferencer;

// Distinct, non-default doubles that are not exact decimals.
class Distinct {
 public:
  double next() { return ++count_ * 1.0009765625 + 1.0 / 3.0; }
  std::vector<double> vector(int n) {
    std::vector<double> values;
    for (int i = 0; i < n; ++i) values.push_back(next());
    return values;
  }
  template <std::size_t N>
  std::array<double, N> array() {
    std::array<double, N> values;
    for (auto& value : values) value = next();
    return values;
  }

 private:
  int count_ = 0;
};

dds::PlantState plant_state(Distinct& d) {
  dds::PlantState m;
  m.vehicle_id = "quad-1";
  m.run_id = 0x1000000000000001ULL;
  m.seq = 41;
  m.sim_time_s = d.next();
  m.x = d.vector(6);
  m.x.push_back(-0.0);  // sign of zero and a denormal must survive bit for bit
  m.x.push_back(5e-324);
  m.u_applied = d.vector(2);
  return m;
}

dds::ControlCommand control_command(Distinct& d) {
  dds::ControlCommand m;
  m.vehicle_id = "quad-2";
  m.run_id = 0x2000000000000002ULL;
  m.seq = 42;
  m.u = d.vector(2);
  m.v = d.array<3>();
  m.source = dds::CommandSource::kFallback;
  m.backup_states = d.vector(12);
  m.backup_inputs = d.vector(2);
  return m;
}

dds::TargetReference target_reference(Distinct& d) {
  dds::TargetReference m;
  m.vehicle_id = "quad-3";
  m.run_id = 0x3000000000000003ULL;
  m.seq = 3;
  m.r = d.array<3>();
  m.requested_at_s = d.next();
  return m;
}

dds::Obstacle obstacle(Distinct& d, std::uint32_t id, dds::ShapeKind kind) {
  dds::Obstacle o;
  o.id = id;
  o.kind = kind;
  o.center = d.array<3>();
  o.radius = d.next();
  o.extent = d.array<3>();
  o.orientation = d.array<4>();
  for (int i = 0; i < 3; ++i) o.vertices.push_back(d.array<3>());
  return o;
}

dds::ObstacleMap obstacle_map(Distinct& d) {
  dds::ObstacleMap m;
  m.vehicle_id = "quad-4";
  m.run_id = 0x4000000000000004ULL;
  m.version = 9000000000ull;
  m.vehicle_radius = d.next();
  m.obstacles.push_back(obstacle(d, 7, dds::ShapeKind::kConvexPolytope));
  m.obstacles.push_back(obstacle(d, 8, dds::ShapeKind::kEllipsoid));
  m.sensing_radius = d.next();
  m.sensed_at = d.array<3>();
  return m;
}

dds::NmpcRequest nmpc_request(Distinct& d) {
  dds::NmpcRequest m;
  m.vehicle_id = "quad-5";
  m.run_id = 0x5000000000000005ULL;
  m.seq = 45;
  m.map_version = 12;
  m.horizon = 3;
  m.state_dim = 2;
  m.input_dim = 1;
  m.x = d.vector(2);
  m.v = d.array<3>();
  m.warm_states = d.vector(8);
  m.warm_inputs = d.vector(3);
  m.deadline_s = d.next();
  return m;
}

dds::NmpcSolution nmpc_solution(Distinct& d) {
  dds::NmpcSolution m;
  m.vehicle_id = "quad-6";
  m.run_id = 0x6000000000000006ULL;
  m.seq = 46;
  m.status = dds::SolverStatus::kLineSearchFailure;
  m.solved = true;
  m.reason = "line search stalled";
  m.map_version = 13;
  m.horizon = 4;
  m.state_dim = 3;
  m.input_dim = 2;
  m.sqp_iterations = 5;
  m.qp_iterations = 17;
  m.solve_time_s = d.next();
  m.kkt_residual = d.next();
  m.states = d.vector(15);
  m.inputs = d.vector(8);
  return m;
}

dds::DsmParts dsm_parts(Distinct& d, std::int32_t critical_step) {
  dds::DsmParts p;
  p.value = d.next();
  p.trajectory = d.next();
  p.terminal_energy = d.next();
  p.obstacles = d.next();
  p.inputs = d.vector(2);
  p.states = d.vector(4);
  p.energy = d.next();
  p.energy_max = d.next();
  p.critical_step = critical_step;
  return p;
}

dds::GovernorStatus governor_status(Distinct& d) {
  dds::GovernorStatus m;
  m.vehicle_id = "quad-7";
  m.run_id = 0x7000000000000007ULL;
  m.seq = 47;
  m.v = d.array<3>();
  m.r = d.array<3>();
  m.kappa = d.next();
  m.dsm = dsm_parts(d, 11);
  m.dsm_candidate = dsm_parts(d, 12);
  m.candidate_evaluated = true;
  m.decision = dds::Decision::kDynamicCheckFailed;
  m.reason = "DSM of the candidate is negative";
  m.source = dds::CommandSource::kNmpc;
  m.static_iterations = 6;
  m.sqp_iterations = 3;
  m.governor_time_s = d.next();
  m.nmpc_time_s = d.next();
  m.transport_time_s = d.next();
  m.total_time_s = d.next();
  return m;
}

dds::SafetyStatus safety_status(Distinct& d) {
  dds::SafetyStatus m;
  m.vehicle_id = "quad-8";
  m.run_id = 0x8000000000000008ULL;
  m.seq = 48;
  m.sim_time_s = d.next();
  m.min_clearance_m = d.next();
  m.nearest_obstacle = 5;
  m.clearance_violated = true;
  m.state_bound_violated = true;
  m.input_bound_violated = true;
  return m;
}

// Values as compared: doubles by their bits, everything else as it is.
std::uint64_t bits(double value) {
  std::uint64_t b;
  std::memcpy(&b, &value, sizeof b);
  return b;
}
template <class T>
T same(const T& value) {
  return value;
}
std::uint64_t same(double value) { return bits(value); }
std::vector<std::uint64_t> same(const std::vector<double>& values) {
  std::vector<std::uint64_t> b;
  for (double value : values) b.push_back(bits(value));
  return b;
}
template <std::size_t N>
std::array<std::uint64_t, N> same(const std::array<double, N>& values) {
  std::array<std::uint64_t, N> b;
  for (std::size_t i = 0; i < N; ++i) b[i] = bits(values[i]);
  return b;
}
std::vector<std::array<std::uint64_t, 3>> same(const std::vector<dds::Vec3>& values) {
  std::vector<std::array<std::uint64_t, 3>> b;
  for (const auto& value : values) b.push_back(same(value));
  return b;
}

#define EXPECT_FIELD(a, b, field) EXPECT_EQ(same((a).field), same((b).field)) << #field

void expect_equal(const dds::PlantState& a, const dds::PlantState& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, sim_time_s);
  EXPECT_FIELD(a, b, x);
  EXPECT_FIELD(a, b, u_applied);
}

void expect_equal(const dds::ControlCommand& a, const dds::ControlCommand& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, u);
  EXPECT_FIELD(a, b, v);
  EXPECT_FIELD(a, b, source);
  EXPECT_FIELD(a, b, backup_states);
  EXPECT_FIELD(a, b, backup_inputs);
}

void expect_equal(const dds::TargetReference& a, const dds::TargetReference& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, r);
  EXPECT_FIELD(a, b, requested_at_s);
}

void expect_equal(const dds::ObstacleMap& a, const dds::ObstacleMap& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, version);
  EXPECT_FIELD(a, b, vehicle_radius);
  EXPECT_FIELD(a, b, sensing_radius);
  EXPECT_FIELD(a, b, sensed_at);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    SCOPED_TRACE("obstacle " + std::to_string(i));
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], id);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], kind);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], center);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], radius);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], extent);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], orientation);
    EXPECT_FIELD(a.obstacles[i], b.obstacles[i], vertices);
  }
}

void expect_equal(const dds::NmpcRequest& a, const dds::NmpcRequest& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, map_version);
  EXPECT_FIELD(a, b, horizon);
  EXPECT_FIELD(a, b, state_dim);
  EXPECT_FIELD(a, b, input_dim);
  EXPECT_FIELD(a, b, x);
  EXPECT_FIELD(a, b, v);
  EXPECT_FIELD(a, b, warm_states);
  EXPECT_FIELD(a, b, warm_inputs);
  EXPECT_FIELD(a, b, deadline_s);
}

void expect_equal(const dds::NmpcSolution& a, const dds::NmpcSolution& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, status);
  EXPECT_FIELD(a, b, solved);
  EXPECT_FIELD(a, b, reason);
  EXPECT_FIELD(a, b, map_version);
  EXPECT_FIELD(a, b, horizon);
  EXPECT_FIELD(a, b, state_dim);
  EXPECT_FIELD(a, b, input_dim);
  EXPECT_FIELD(a, b, sqp_iterations);
  EXPECT_FIELD(a, b, qp_iterations);
  EXPECT_FIELD(a, b, solve_time_s);
  EXPECT_FIELD(a, b, kkt_residual);
  EXPECT_FIELD(a, b, states);
  EXPECT_FIELD(a, b, inputs);
}

void expect_equal(const dds::DsmParts& a, const dds::DsmParts& b) {
  EXPECT_FIELD(a, b, value);
  EXPECT_FIELD(a, b, trajectory);
  EXPECT_FIELD(a, b, terminal_energy);
  EXPECT_FIELD(a, b, obstacles);
  EXPECT_FIELD(a, b, inputs);
  EXPECT_FIELD(a, b, states);
  EXPECT_FIELD(a, b, energy);
  EXPECT_FIELD(a, b, energy_max);
  EXPECT_FIELD(a, b, critical_step);
}

void expect_equal(const dds::GovernorStatus& a, const dds::GovernorStatus& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, v);
  EXPECT_FIELD(a, b, r);
  EXPECT_FIELD(a, b, kappa);
  {
    SCOPED_TRACE("dsm");
    expect_equal(a.dsm, b.dsm);
  }
  {
    SCOPED_TRACE("dsm_candidate");
    expect_equal(a.dsm_candidate, b.dsm_candidate);
  }
  EXPECT_FIELD(a, b, candidate_evaluated);
  EXPECT_FIELD(a, b, decision);
  EXPECT_FIELD(a, b, reason);
  EXPECT_FIELD(a, b, source);
  EXPECT_FIELD(a, b, static_iterations);
  EXPECT_FIELD(a, b, sqp_iterations);
  EXPECT_FIELD(a, b, governor_time_s);
  EXPECT_FIELD(a, b, nmpc_time_s);
  EXPECT_FIELD(a, b, transport_time_s);
  EXPECT_FIELD(a, b, total_time_s);
}

void expect_equal(const dds::SafetyStatus& a, const dds::SafetyStatus& b) {
  EXPECT_FIELD(a, b, vehicle_id);
  EXPECT_FIELD(a, b, run_id);
  EXPECT_FIELD(a, b, seq);
  EXPECT_FIELD(a, b, sim_time_s);
  EXPECT_FIELD(a, b, min_clearance_m);
  EXPECT_FIELD(a, b, nearest_obstacle);
  EXPECT_FIELD(a, b, clearance_violated);
  EXPECT_FIELD(a, b, state_bound_violated);
  EXPECT_FIELD(a, b, input_bound_violated);
}

// Every field of the message, recursively, is set to a non-default value (repeated: non-empty).
void expect_all_fields_set(const Message& message, const std::string& where) {
  const auto* descriptor = message.GetDescriptor();
  const auto* reflection = message.GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const auto* field = descriptor->field(i);
    const std::string name = where + "." + field->name();
    if (field->is_repeated()) {
      EXPECT_GT(reflection->FieldSize(message, field), 0) << name << " is empty";
      if (field->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
        for (int j = 0; j < reflection->FieldSize(message, field); ++j) {
          expect_all_fields_set(reflection->GetRepeatedMessage(message, field, j), name);
        }
      }
    } else {
      EXPECT_TRUE(reflection->HasField(message, field)) << name << " is left at its default";
      if (field->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
        expect_all_fields_set(reflection->GetMessage(message, field), name);
      }
    }
  }
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string varint(std::uint64_t n) {
  std::string bytes;
  for (; n >= 0x80; n >>= 7) bytes.push_back(static_cast<char>((n & 0x7f) | 0x80));
  bytes.push_back(static_cast<char>(n));
  return bytes;
}

RecordHeader full_header() {
  RecordHeader header;
  header.set_created_unix_ns(1700000000123456789);
  header.set_scenario_path("deploy/scenarios/paper.textproto");
  header.set_scenario_text("name: \"paper\"\nworld { obstacles { circle { radius: 0.5 } } }\n");
  header.set_controller("fg-nmpc");
  header.set_horizon(20);
  header.set_mode("lockstep");
  header.set_domain_id(17);
  (*header.mutable_vendors())["governor"] = "cyclonedds";
  (*header.mutable_vendors())["nmpc"] = "fastdds";
  header.set_fgnmpc_version("9.9.9-test");
  header.set_notes("recorded by the unit test");
  header.set_run_id("00000000000000ab");
  header.set_vehicle_id("quad-1");
  header.set_dds_security("on");
  return header;
}

// Reads an expected error: the message must contain every part.
template <class Action>
void expect_record_error(Action action, const std::vector<std::string>& parts) {
  try {
    action();
    ADD_FAILURE() << "no RecordError";
  } catch (const RecordError& error) {
    for (const auto& part : parts)
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos)
          << "'" << error.what() << "' does not mention '" << part << "'";
  }
}

class TopicRecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "fg_record_test_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  // A record of n plant states; entry_offsets gets the byte offset of each sample's entry.
  std::string plant_record(const std::string& name, int n, std::vector<std::uint64_t>* entry_offsets) {
    const std::string path = file(name);
    RecordWriter writer(path, full_header());
    Distinct d;
    for (int i = 0; i < n; ++i) {
      entry_offsets->push_back(fs::file_size(path));
      auto state = plant_state(d);
      state.seq = i;
      writer.append(state, dds::topics::kPlantState, 1000 + i, 900 + i, "plant_sim");
    }
    writer.close();
    return path;
  }

  fs::path dir_;
};
// The suite name in lower case, so that `ctest -R record` selects it.
using topic_record = TopicRecordTest;

TEST_F(topic_record, EveryTypeRoundTripsExactlyThroughAFile) {
  Distinct d;
  const auto plant = plant_state(d);
  const auto command = control_command(d);
  const auto target = target_reference(d);
  const auto map = obstacle_map(d);
  const auto request = nmpc_request(d);
  const auto solution = nmpc_solution(d);
  const auto governor = governor_status(d);
  const auto safety = safety_status(d);

  const std::string path = file("all.fgrec");
  {
    RecordWriter writer(path, full_header());
    writer.append(plant, dds::topics::kPlantState, 101, 1, "writer-0");
    writer.append(command, dds::topics::kControlCommand, 102, 2, "writer-1");
    writer.append(target, dds::topics::kTarget, 103, 3, "writer-2");
    writer.append(map, dds::topics::kObstacles, 104, 4, "writer-3");
    writer.append(request, dds::topics::kNmpcRequest, 105, 5, "writer-4");
    writer.append(solution, dds::topics::kNmpcSolution, 106, 6, "writer-5");
    writer.append(governor, dds::topics::kGovernorStatus, 107, 7, "writer-6");
    writer.append(safety, dds::topics::kSafety, 108, 8, "writer-7");
    EXPECT_EQ(writer.total(), 8u);
  }

  RecordReader reader(path);
  std::vector<Sample> samples;
  for (Sample sample; reader.next(&sample);) samples.push_back(sample);
  EXPECT_FALSE(reader.truncated());
  ASSERT_EQ(samples.size(), 8u);
  EXPECT_EQ(reader.samples_read(), 8u);

  const std::vector<std::string> topics = {
      dds::topics::kPlantState,  dds::topics::kControlCommand, dds::topics::kTarget,         dds::topics::kObstacles,
      dds::topics::kNmpcRequest, dds::topics::kNmpcSolution,   dds::topics::kGovernorStatus, dds::topics::kSafety};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].topic(), topics[i]);
    EXPECT_EQ(samples[i].receive_time_ns(), static_cast<std::int64_t>(101 + i));
    EXPECT_EQ(samples[i].source_time_ns(), static_cast<std::int64_t>(1 + i));
    EXPECT_EQ(samples[i].writer(), "writer-" + std::to_string(i));
    EXPECT_EQ(static_cast<int>(payload_type(samples[i])), static_cast<int>(i));
  }
  EXPECT_EQ(samples[0].type_name(), "fg::msg::PlantState");

  dds::PlantState plant_back;
  from_proto(samples[0].plant_state(), &plant_back);
  expect_equal(plant, plant_back);
  dds::ControlCommand command_back;
  from_proto(samples[1].control_command(), &command_back);
  expect_equal(command, command_back);
  dds::TargetReference target_back;
  from_proto(samples[2].target_reference(), &target_back);
  expect_equal(target, target_back);
  dds::ObstacleMap map_back;
  from_proto(samples[3].obstacle_map(), &map_back);
  expect_equal(map, map_back);
  dds::NmpcRequest request_back;
  from_proto(samples[4].nmpc_request(), &request_back);
  expect_equal(request, request_back);
  dds::NmpcSolution solution_back;
  from_proto(samples[5].nmpc_solution(), &solution_back);
  expect_equal(solution, solution_back);
  dds::GovernorStatus governor_back;
  from_proto(samples[6].governor_status(), &governor_back);
  expect_equal(governor, governor_back);
  dds::SafetyStatus safety_back;
  from_proto(samples[7].safety_status(), &safety_back);
  expect_equal(safety, safety_back);
}

// Together with the round trip this shows no field is dropped on the way to the record.
TEST_F(topic_record, EveryRecordFieldIsFilledFromTheStruct) {
  Distinct d;
  const std::vector<Sample> samples = {
      make_sample(plant_state(d), "t", 1, 1, "w"),      make_sample(control_command(d), "t", 1, 1, "w"),
      make_sample(target_reference(d), "t", 1, 1, "w"), make_sample(obstacle_map(d), "t", 1, 1, "w"),
      make_sample(nmpc_request(d), "t", 1, 1, "w"),     make_sample(nmpc_solution(d), "t", 1, 1, "w"),
      make_sample(governor_status(d), "t", 1, 1, "w"),  make_sample(safety_status(d), "t", 1, 1, "w")};
  for (const auto& sample : samples) {
    const auto* field =
        sample.GetReflection()->GetOneofFieldDescriptor(sample, Sample::descriptor()->FindOneofByName("payload"));
    ASSERT_NE(field, nullptr);
    expect_all_fields_set(sample.GetReflection()->GetMessage(sample, field), field->name());
  }
}

TEST_F(topic_record, HeaderRoundTrips) {
  const std::string path = file("header.fgrec");
  const RecordHeader header = full_header();
  RecordWriter(path, header).close();

  RecordReader reader(path);
  RecordHeader expected = header;
  expected.set_format_version(kRecordFormatVersion);
  std::string difference;
  MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&difference);
  EXPECT_TRUE(differencer.Compare(expected, reader.header())) << difference;
  expect_all_fields_set(reader.header(), "RecordHeader");
  Sample sample;
  EXPECT_FALSE(reader.next(&sample));
  EXPECT_FALSE(reader.truncated());
}

TEST_F(topic_record, WriterStampsCreationTimeAndVersionWhenLeftEmpty) {
  const std::string path = file("stamped.fgrec");
  RecordWriter writer(path, RecordHeader());
  EXPECT_EQ(writer.header().format_version(), kRecordFormatVersion);
  EXPECT_GT(writer.header().created_unix_ns(), 1600000000000000000);
  EXPECT_FALSE(writer.header().fgnmpc_version().empty());
  writer.close();
  EXPECT_EQ(RecordReader(path).header().created_unix_ns(), writer.header().created_unix_ns());
}

TEST_F(topic_record, WriterCountsSamplesPerTopic) {
  Distinct d;
  RecordWriter writer(file("counts.fgrec"), full_header());
  for (int i = 0; i < 3; ++i) writer.append(plant_state(d), dds::topics::kPlantState, i, i, "plant");
  writer.append(safety_status(d), dds::topics::kSafety, 9, 9, "perception");
  const std::map<std::string, std::uint64_t> expected = {{dds::topics::kPlantState, 3}, {dds::topics::kSafety, 1}};
  EXPECT_EQ(writer.counts(), expected);
  EXPECT_EQ(writer.total(), 4u);
}

TEST_F(topic_record, ConcurrentAppendsAllArrive) {
  const std::string path = file("threads.fgrec");
  constexpr int kThreads = 4;
  constexpr int kPerThread = 200;
  {
    RecordWriter writer(path, full_header());
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&writer, t] {
        Distinct d;
        for (int i = 0; i < kPerThread; ++i) {
          writer.append(plant_state(d), "topic/" + std::to_string(t), i, i, "thread");
        }
      });
    }
    for (auto& thread : threads) thread.join();
    EXPECT_EQ(writer.total(), static_cast<std::uint64_t>(kThreads * kPerThread));
  }
  RecordReader reader(path);
  std::map<std::string, int> counts;
  for (Sample sample; reader.next(&sample);) ++counts[sample.topic()];
  EXPECT_FALSE(reader.truncated());
  ASSERT_EQ(counts.size(), static_cast<std::size_t>(kThreads));
  for (const auto& [topic, count] : counts) EXPECT_EQ(count, kPerThread) << topic;
}

// A writer killed without closing loses nothing it appended: there is no user-space buffer.
TEST_F(topic_record, KilledWriterLosesNothingAppended) {
  const std::string path = file("killed.fgrec");
  constexpr int kSamples = 50;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      RecordWriter writer(path, full_header());
      Distinct d;
      for (int i = 0; i < kSamples; ++i) writer.append(plant_state(d), dds::topics::kPlantState, i, i, "plant");
      ::kill(::getpid(), SIGKILL);
    } catch (...) {
      // Falls through: a child that exits instead of being killed fails the parent's check.
    }
    ::_exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  RecordReader reader(path);
  int read = 0;
  for (Sample sample; reader.next(&sample);) ++read;
  EXPECT_EQ(read, kSamples);
  EXPECT_FALSE(reader.truncated());
}

TEST_F(topic_record, TruncatedLastEntryYieldsEarlierSamplesAndAFlag) {
  std::vector<std::uint64_t> offsets;
  const std::string path = plant_record("whole.fgrec", 5, &offsets);
  const std::string bytes = read_bytes(path);
  const std::uint64_t last = offsets.back();

  for (std::uint64_t cut = last + 1; cut < bytes.size(); ++cut) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    const std::string cut_path = file("cut.fgrec");
    write_bytes(cut_path, bytes.substr(0, cut));
    RecordReader reader(cut_path);
    std::vector<std::int64_t> seqs;
    for (Sample sample; reader.next(&sample);) seqs.push_back(sample.plant_state().seq());
    EXPECT_EQ(seqs, (std::vector<std::int64_t>{0, 1, 2, 3}));
    EXPECT_TRUE(reader.truncated());
    EXPECT_EQ(reader.truncated_bytes(), cut - last);
    Sample sample;
    EXPECT_FALSE(reader.next(&sample));
  }

  // Cut exactly between entries: a complete, shorter record.
  const std::string boundary_path = file("boundary.fgrec");
  write_bytes(boundary_path, bytes.substr(0, last));
  RecordReader reader(boundary_path);
  int read = 0;
  for (Sample sample; reader.next(&sample);) ++read;
  EXPECT_EQ(read, 4);
  EXPECT_FALSE(reader.truncated());
}

TEST_F(topic_record, CorruptEntriesAreRejectedWithFileAndOffset) {
  std::vector<std::uint64_t> offsets;
  const std::string path = plant_record("good.fgrec", 3, &offsets);
  const std::string bytes = read_bytes(path);
  const std::uint64_t second = offsets[1];
  const std::uint64_t third = offsets[2];

  const auto read_all = [](const std::string& corrupt_path) {
    return [corrupt_path] {
      RecordReader reader(corrupt_path);
      for (Sample sample; reader.next(&sample);) {
      }
    };
  };

  // A length prefix that never ends.
  std::string endless = bytes;
  endless.replace(second, 11, std::string(11, '\xff'));
  const std::string endless_path = file("endless.fgrec");
  write_bytes(endless_path, endless);
  expect_record_error(read_all(endless_path), {endless_path, "byte offset " + std::to_string(second), "length"});

  // A length beyond any sample.
  std::string huge = bytes.substr(0, second) + varint(kMaxEntryBytes + 1) + bytes.substr(third);
  const std::string huge_path = file("huge.fgrec");
  write_bytes(huge_path, huge);
  expect_record_error(read_all(huge_path), {huge_path, "byte offset " + std::to_string(second), "exceeds"});

  // Garbage where the second sample's bytes were.
  std::string garbage = bytes;
  const std::size_t body = second + varint(third - second).size();
  garbage.replace(body, third - body, std::string(third - body, '\xff'));
  const std::string garbage_path = file("garbage.fgrec");
  write_bytes(garbage_path, garbage);
  expect_record_error(read_all(garbage_path), {garbage_path, "byte offset " + std::to_string(second), "parse"});

  // A well-formed entry whose payload is not what its type_name says.
  Distinct d;
  Sample mislabelled = make_sample(plant_state(d), dds::topics::kPlantState, 1, 1, "plant");
  mislabelled.set_type_name("fg::msg::SafetyStatus");
  const std::string entry = mislabelled.SerializeAsString();
  const std::string mislabelled_path = file("mislabelled.fgrec");
  write_bytes(mislabelled_path, bytes.substr(0, third) + varint(entry.size()) + entry);
  expect_record_error(read_all(mislabelled_path),
                      {mislabelled_path, "byte offset " + std::to_string(third), "fg::msg::SafetyStatus"});

  // The samples before a corrupt entry are still read.
  RecordReader reader(garbage_path);
  Sample sample;
  ASSERT_TRUE(reader.next(&sample));
  EXPECT_EQ(sample.plant_state().seq(), 0);
  EXPECT_THROW(reader.next(&sample), RecordError);
  EXPECT_THROW(reader.next(&sample), RecordError) << "a reader past a corrupt entry must not resynchronise";
}

TEST_F(topic_record, MissingFileErrorNamesIt) {
  const std::string missing = file("no-such-record.fgrec");
  expect_record_error([&] { RecordReader reader(missing); }, {missing, "No such file"});
  const std::string unwritable = file("no-such-dir/record.fgrec");
  expect_record_error([&] { RecordWriter writer(unwritable, RecordHeader()); }, {unwritable});
}

TEST_F(topic_record, ForeignFilesAreRejected) {
  const std::string text = file("notes.txt");
  write_bytes(text, "these are not the samples you are looking for\n");
  expect_record_error([&] { RecordReader reader(text); }, {text, "not an fgnmpc record"});

  const std::string empty = file("empty.fgrec");
  write_bytes(empty, "");
  expect_record_error([&] { RecordReader reader(empty); }, {empty, "not an fgnmpc record"});

  const std::string headless = file("headless.fgrec");
  write_bytes(headless, std::string(kRecordMagic));
  expect_record_error([&] { RecordReader reader(headless); }, {headless, "no complete header"});

  RecordHeader future = full_header();
  future.set_format_version(kRecordFormatVersion + 1);
  const std::string future_path = file("future.fgrec");
  write_bytes(future_path, std::string(kRecordMagic) + varint(future.ByteSizeLong()) + future.SerializeAsString());
  expect_record_error([&] { RecordReader reader(future_path); },
                      {future_path, "format version " + std::to_string(kRecordFormatVersion + 1)});
}

TEST_F(topic_record, BadRecordMessagesAreRejectedByFromProto) {
  ControlCommand short_v;
  short_v.add_v(1.0);
  dds::ControlCommand command;
  expect_record_error([&] { from_proto(short_v, &command); }, {"ControlCommand.v", "1 values"});

  NmpcSolution unknown_status;
  unknown_status.set_status(static_cast<SolverStatus>(dds::kSolverStatusCount));
  dds::NmpcSolution solution;
  expect_record_error([&] { from_proto(unknown_status, &solution); }, {"NmpcSolution.status"});
}

TEST_F(topic_record, WriterRefusesBadSamplesAndAppendsAfterClose) {
  RecordWriter writer(file("refuse.fgrec"), full_header());
  Sample no_payload;
  no_payload.set_topic(dds::topics::kPlantState);
  expect_record_error([&] { writer.append(no_payload); }, {"no payload"});
  Distinct d;
  expect_record_error([&] { writer.append(plant_state(d), "", 1, 1, "plant"); }, {"without a topic"});
  writer.close();
  expect_record_error([&] { writer.append(plant_state(d), dds::topics::kPlantState, 1, 1, "plant"); }, {"closed"});
  EXPECT_EQ(writer.total(), 0u);
}

TEST_F(topic_record, JsonAndLineForms) {
  Distinct d;
  const Sample sample = make_sample(plant_state(d), dds::topics::kPlantState, 1700000000123456789, 5, "plant_sim");
  const std::string json = to_json(sample);
  EXPECT_EQ(json.find('\n'), std::string::npos);
  for (const char* name : {"\"receive_time_ns\"", "\"plant_state\"", "\"u_applied\"", "\"type_name\""}) {
    EXPECT_NE(json.find(name), std::string::npos) << name << " missing in " << json;
  }
  Sample parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok());
  EXPECT_TRUE(MessageDifferencer::Equals(sample, parsed));

  Distinct zeros_d;
  auto zero_seq = safety_status(zeros_d);
  zero_seq.seq = 0;
  EXPECT_NE(to_json(make_sample(zero_seq, dds::topics::kSafety, 0, 0, "w")).find("\"seq\":\"0\""), std::string::npos);
  EXPECT_NE(to_json(full_header()).find("\"scenario_text\""), std::string::npos);

  const std::string line = to_line(sample);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.rfind("1700000000.123456789 fg/plant/state [plant_sim] vehicle_id: \"quad-1\" seq: 41", 0), 0u)
      << line;
}

}  // namespace
}  // namespace fg::record
