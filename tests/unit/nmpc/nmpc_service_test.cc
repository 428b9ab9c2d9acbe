// The NMPC service's solver over in-memory topics, without DDS: it answers each request with the
// map version the request names, waits for a newer map (at most half the time granted, then the
// newest), takes maps only from the vehicle's perception, and refuses a request that is not one,
// saying why.
#include "services/nmpc/nmpc_service.h"

#include "common/config/scenario.h"
#include "services/common/convert.h"
#include "tests/support/in_memory_topics.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

namespace fg::services {
namespace {

using namespace std::chrono_literals;
using test_support::reader_of;
using test_support::Topic;
using test_support::writer_of;

class NmpcServiceTest : public ::testing::Test {
 protected:
  static constexpr int kHorizon = 5;
  NmpcServiceTest()
      : scenario_(config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto")),
        stack_(scenario_, kHorizon),
        service_(scenario_, "uav0", test_support::discovery_of({{"perception-w", "perception"}, {"stranger-w", ""}}),
                 faults_) {
    service_.attach(maps_, requests_, solutions_);
  }
  ~NmpcServiceTest() override { service_.detach(); }

  dds::ObstacleMap map(std::uint64_t version, int obstacles) const {
    dds::ObstacleMap m;
    m.vehicle_id = "uav0";
    m.version = version;
    m.vehicle_radius = scenario_.vehicle.collision_radius;
    for (int i = 0; i < obstacles; ++i)
      m.obstacles.push_back(
          to_message(scenario_.obstacles[static_cast<std::size_t>(i)], static_cast<std::uint32_t>(i)));
    return m;
  }
  // Hover at the start toward a reference 0.5 m to the side: a warm start the SQP solves.
  dds::NmpcRequest request(std::int64_t seq, std::uint64_t map_version, double deadline_s = 1.0) const {
    Request r;
    r.seq = seq;
    r.x = scenario_.initial_state;
    r.v = stack_.plant.reference_of_state(r.x);
    r.v(0) += 0.5;
    const Model::Input hover = stack_.plant.equilibrium_input(stack_.plant.reference_of_state(r.x));
    r.warm_start.states.assign(kHorizon + 1, r.x);
    r.warm_start.inputs.assign(kHorizon, hover);
    dds::NmpcRequest m = to_message(r, "uav0", map_version, deadline_s);
    m.seq = seq;
    return m;
  }
  void deliver_map(const dds::ObstacleMap& m, const std::string& writer) {
    maps_topic_.deliver(m, writer);
    service_.on_maps();
  }
  void deliver_request(const dds::NmpcRequest& r) {
    requests_topic_.deliver(r, "governor-w");
    service_.on_requests();
  }
  std::vector<dds::NmpcSolution> answers() { return solutions_topic_.written_so_far(); }
  // The main thread's part until an answer is written (at most 3 s).
  std::vector<dds::NmpcSolution> answers_once_expired() {
    for (const auto until = std::chrono::steady_clock::now() + 3s;
         answers().empty() && std::chrono::steady_clock::now() < until;)
      service_.serve_expired();
    return answers();
  }

  config::LoadedScenario scenario_;
  ControlStack stack_;
  AnswerFaults faults_{AnswerFaultSettings{}};
  Topic<dds::ObstacleMap> maps_topic_;
  Topic<dds::NmpcRequest> requests_topic_;
  Topic<dds::NmpcSolution> solutions_topic_;
  dds::Reader<dds::ObstacleMap> maps_ = reader_of(maps_topic_);
  dds::Reader<dds::NmpcRequest> requests_ = reader_of(requests_topic_);
  dds::Writer<dds::NmpcSolution> solutions_ = writer_of(solutions_topic_);
  NmpcService service_;
};

TEST_F(NmpcServiceTest, AnswersWithTheMapTheRequestNames) {
  deliver_map(map(100, 0), "perception-w");
  deliver_map(map(200, 3), "perception-w");
  deliver_request(request(7, 100));
  deliver_request(request(8, 200));
  const auto a = answers();
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].seq, 7);
  EXPECT_EQ(a[0].map_version, 100u) << "a kept older version is used when the request names it";
  EXPECT_EQ(a[1].map_version, 200u);
  for (const auto& answer : a) {
    EXPECT_TRUE(answer.solved) << answer.reason;
    EXPECT_EQ(answer.horizon, kHorizon);
    EXPECT_EQ(answer.states.size(), static_cast<std::size_t>((kHorizon + 1) * Model::kStates));
  }
  EXPECT_EQ(service_.answered(), 2u);
}

TEST_F(NmpcServiceTest, ARequestNamingANewerMapWaitsForIt) {
  deliver_map(map(100, 0), "perception-w");
  deliver_request(request(1, 200, 5.0));
  EXPECT_TRUE(answers().empty()) << "answered before the map it names came";
  deliver_map(map(200, 2), "perception-w");
  const auto a = answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].map_version, 200u);
}

TEST_F(NmpcServiceTest, AMapThatNeverComesGivesTheNewestAfterHalfTheTimeGranted) {
  deliver_map(map(100, 0), "perception-w");
  deliver_request(request(1, 300, 0.2));
  EXPECT_TRUE(answers().empty());
  const auto a = answers_once_expired();
  ASSERT_EQ(a.size(), 1u) << "the waiting request was never answered";
  EXPECT_EQ(a[0].map_version, 100u);
}

TEST_F(NmpcServiceTest, TakesMapsOnlyFromTheVehiclesPerception) {
  deliver_map(map(900, 0), "stranger-w");  // refused: not perception's (an empty map would blind the solver)
  deliver_map(map(100, 3), "perception-w");
  // Names the stranger's version, never taken: it waits for it, then has the newest, perception's.
  deliver_request(request(1, 900, 0.2));
  const auto a = answers_once_expired();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].map_version, 100u);
}

TEST_F(NmpcServiceTest, RefusesARequestThatIsNotOneSayingWhy) {
  deliver_map(map(100, 0), "perception-w");
  dds::NmpcRequest broken = request(4, 100);
  broken.x.resize(3);
  deliver_request(broken);
  const auto a = answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].seq, 4);
  EXPECT_EQ(a[0].status, dds::SolverStatus::kRejected);
  EXPECT_FALSE(a[0].solved);
  EXPECT_NE(a[0].reason.find("request refused"), std::string::npos) << a[0].reason;
}

TEST_F(NmpcServiceTest, TakesNothingOnceDetached) {
  deliver_map(map(100, 0), "perception-w");
  service_.detach();
  deliver_request(request(1, 100));
  EXPECT_TRUE(answers().empty());
}

}  // namespace
}  // namespace fg::services
