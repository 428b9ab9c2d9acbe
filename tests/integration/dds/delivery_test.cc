// Delivery guarantees across all four vendor pairs: a late joiner gets the latched obstacle map
// within 2 s; a 1,000-obstacle map crosses intact; killing a writer process (kill -9) raises
// deadline-missed within twice the deadline and liveliness-lost within twice the lease, and no
// deadline missed on an unwatched reader; requests answered on the delivery thread
// (ReaderOptions::on_data_available) arrive; a writer's wait_for_acknowledgments returns once its
// reader has every sample; a frozen reader never stops its writer.
#include "tests/integration/dds/dds_test_support.h"
#include "tests/unit/dds/samples.h"

#include <gtest/gtest.h>

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <atomic>
#include <csignal>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace fg::dds::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kLateJoinerDeadline(2000);
constexpr milliseconds kCommandDeadline(100);
constexpr milliseconds kLivelinessLease(500);
constexpr milliseconds kProbePeriod(20);

class DdsDelivery : public ::testing::TestWithParam<int> {
 protected:
  VendorPair pair() const { return all_vendor_pairs()[static_cast<std::size_t>(GetParam())]; }
};

TEST_P(DdsDelivery, LateJoinerGetsTheLatchedMapWithinTwoSeconds) {
  const int domain_id = domains::kLateJoiner + GetParam();
  auto publisher = participant(pair().writer, domain_id, "late-joiner-publisher");
  auto writer = publisher->writer<ObstacleMap>(topics::kObstacles, QosProfile::kLatched);
  const ObstacleMap map = sample<ObstacleMap>();
  writer->write(map);
  std::this_thread::sleep_for(milliseconds(300));

  const auto joined = Clock::now();
  auto late = participant(pair().reader, domain_id, "late-joiner");
  auto reader = late->reader<ObstacleMap>(topics::kObstacles, QosProfile::kLatched);
  ObstacleMap got;
  const bool arrived = reader->take_within(got, kLateJoinerDeadline - (Clock::now() - joined));
  ASSERT_TRUE(arrived) << "no latched map within " << kLateJoinerDeadline.count() << " ms of joining";
  EXPECT_EQ(describe(got), describe(map));
}

TEST_P(DdsDelivery, ThousandObstacleMapCrossesIntact) {
  const int domain_id = domains::kLargeMap + GetParam();
  auto publisher = participant(pair().writer, domain_id, "large-map-publisher");
  auto subscriber = participant(pair().reader, domain_id, "large-map-subscriber");
  auto reader = subscriber->reader<ObstacleMap>(topics::kObstacles, QosProfile::kLatched);
  auto writer = publisher->writer<ObstacleMap>(topics::kObstacles, QosProfile::kLatched);
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout));
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout));
  const ObstacleMap map = large_obstacle_map(1000);
  writer->write(map);
  ObstacleMap got;
  ASSERT_TRUE(reader->take_within(got, kSampleTimeout));
  ASSERT_EQ(got.obstacles.size(), 1000u);
  EXPECT_TRUE(describe(got) == describe(map)) << "the 1,000-obstacle map changed on the way";
  EXPECT_EQ(reader->status().rejected, 0u);
}

// wait_for_acknowledgments: 300 states written back to back (the plant's writer history, a reader
// that keeps them all) are all in the reader's hands once it returns true, as the plant relies on
// before it goes (services/plant_sim).
TEST_P(DdsDelivery, AcknowledgedMeansEverySampleArrived) {
  const int domain_id = domains::kAcknowledged + GetParam();
  constexpr int kStates = 300;
  auto publisher = participant(pair().writer, domain_id, "acknowledged-publisher");
  auto subscriber = participant(pair().reader, domain_id, "acknowledged-subscriber");
  QosOptions keep_all_of_them;
  keep_all_of_them.history_depth = 1024;
  auto reader = subscriber->reader<PlantState>(topics::kPlantState, QosProfile::kState, keep_all_of_them);
  auto writer = publisher->writer<PlantState>(topics::kPlantState, QosProfile::kState, keep_all_of_them);
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout));
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout));
  PlantState state = sample<PlantState>();
  for (int k = 0; k < kStates; ++k) {
    state.seq = k;
    writer->write(state);
  }
  ASSERT_TRUE(writer->wait_for_acknowledgments(kSampleTimeout)) << "not acknowledged within 10 s";
  std::vector<bool> seen(kStates, false);
  int distinct = 0;
  PlantState got;
  while (reader->take(got)) {
    ASSERT_GE(got.seq, 0);
    ASSERT_LT(got.seq, kStates);
    distinct += !seen[static_cast<std::size_t>(got.seq)];
    seen[static_cast<std::size_t>(got.seq)] = true;
  }
  EXPECT_EQ(distinct, kStates) << "acknowledged, yet not every state had arrived";
}

// The probe process, killed with SIGKILL at the latest when the test ends.
class Probe {
 public:
  Probe(Vendor vendor, int domain_id, const char* topics = "command") {
    const std::string domain = std::to_string(domain_id);
    const std::string period = std::to_string(kProbePeriod.count());
    const std::string deadline = std::to_string(kCommandDeadline.count());
    const std::string lease = std::to_string(kLivelinessLease.count());
    pid_ = fork();
    if (pid_ == 0) {
      execl(FG_DDS_PROBE, FG_DDS_PROBE, "--vendor", vendor_name(vendor), "--domain", domain.c_str(), "--topics", topics,
            "--period-ms", period.c_str(), "--deadline-ms", deadline.c_str(), "--lease-ms", lease.c_str(), "--seconds",
            "30", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Probe() { kill_now(); }
  Probe(const Probe&) = delete;
  Probe& operator=(const Probe&) = delete;

  bool started() const { return pid_ > 0; }
  void signal(int signal_number) const {
    if (pid_ > 0) ::kill(pid_, signal_number);
  }
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

// Five of the probe's commands, each within the match timeout: the probe is there and writing.
void take_five_commands(Reader<ControlCommand>& reader) {
  ControlCommand command;
  for (int received = 0; received < 5; ++received) {
    ASSERT_TRUE(reader.take_within(command, kMatchTimeout)) << "the probe's commands never arrived";
  }
}

TEST_P(DdsDelivery, KilledWriterRaisesDeadlineMissedAndLivelinessLost) {
  const int domain_id = domains::kKilledWriter + GetParam();
  auto subscriber = participant(pair().reader, domain_id, "killed-writer-subscriber");
  QosOptions options;
  options.deadline = kCommandDeadline;
  options.liveliness_lease = kLivelinessLease;
  auto reader = subscriber->reader<ControlCommand>(topics::kControlCommand, QosProfile::kCommand, options);

  Probe probe(pair().writer, domain_id);
  ASSERT_TRUE(probe.started());
  ASSERT_NO_FATAL_FAILURE(take_five_commands(*reader));
  ControlCommand command;
  while (reader->take(command)) {
  }
  const ReaderStatus before = reader->status();
  EXPECT_GE(before.alive_writers, 1);

  probe.kill_now();
  const auto killed = Clock::now();
  std::optional<Clock::duration> deadline_missed_after;
  std::optional<Clock::duration> liveliness_lost_after;
  while (Clock::now() - killed < 4 * kLivelinessLease && !(deadline_missed_after && liveliness_lost_after)) {
    const ReaderStatus now = reader->status();
    if (!deadline_missed_after && now.deadline_missed > before.deadline_missed) {
      deadline_missed_after = Clock::now() - killed;
    }
    if (!liveliness_lost_after && now.liveliness_lost > before.liveliness_lost) {
      liveliness_lost_after = Clock::now() - killed;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_TRUE(deadline_missed_after.has_value()) << "no deadline missed after kill -9";
  ASSERT_TRUE(liveliness_lost_after.has_value()) << "no liveliness lost after kill -9";
  EXPECT_LE(*deadline_missed_after, 2 * kCommandDeadline);
  EXPECT_LE(*liveliness_lost_after, 2 * kLivelinessLease);
  EXPECT_EQ(reader->status().alive_writers, 0);
}

// An unwatched reader (QosOptions::unwatched, as fgctl's recorder opens them) matches a writer
// that offers a deadline and a liveliness lease, takes its samples, and raises no deadline missed
// when that writer is killed (liveliness is left alone: Cyclone reports it by the writer's offered
// lease, as the DDS spec has it, whatever the reader requests); a writer cannot be unwatched.
TEST_P(DdsDelivery, UnwatchedReaderTakesFromAWatchedWriterAndMissesNoDeadline) {
  const int domain_id = domains::kUnwatched + GetParam();
  auto subscriber = participant(pair().reader, domain_id, "unwatched-subscriber");
  QosOptions unwatched;
  unwatched.unwatched = true;
  EXPECT_THROW(subscriber->writer<ControlCommand>(topics::kControlCommand, QosProfile::kCommand, unwatched), DdsError);
  auto reader = subscriber->reader<ControlCommand>(topics::kControlCommand, QosProfile::kCommand, unwatched);

  Probe probe(pair().writer, domain_id);
  ASSERT_TRUE(probe.started());
  ASSERT_NO_FATAL_FAILURE(take_five_commands(*reader));
  probe.kill_now();
  std::this_thread::sleep_for(4 * kCommandDeadline);
  EXPECT_EQ(reader->status().deadline_missed, 0u) << "an unwatched reader watched the deadline";
}

// A reader frozen (SIGSTOP, in its own process) while a keep-last writer of 32 goes on writing
// 100 kB maps: 2 MB it never acknowledges, above Cyclone's high-water mark of unacknowledged data
// (500 kB; a reliable write that blocks past max_blocking_time would fail and stop the service).
// Every write goes through, on both vendors, frozen and thawed: a stalled observer (a recorder, a
// `fgctl topic echo` under Ctrl-Z) never stops the loop's writers.
TEST_P(DdsDelivery, FrozenReaderNeverStopsTheWriter) {
  const int domain_id = domains::kFrozenReader + GetParam();
  auto publisher = participant(pair().writer, domain_id, "frozen-reader-publisher");
  QosOptions history;
  history.history_depth = 32;
  auto writer = publisher->writer<ObstacleMap>(topics::kObstacles, QosProfile::kState, history);
  Probe reader(pair().reader, domain_id, "map-reader");
  ASSERT_TRUE(reader.started());
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout)) << "the probe's reader never matched";
  std::this_thread::sleep_for(milliseconds(300));  // the reader's side of the match
  ObstacleMap map = large_obstacle_map(1000);
  reader.signal(SIGSTOP);
  for (int i = 0; i < 20; ++i) {
    map.version = static_cast<std::uint64_t>(i + 1);
    ASSERT_NO_THROW(writer->write(map)) << "write " << i << " behind the frozen reader";
  }
  EXPECT_EQ(writer->status().written, 20u);
  EXPECT_EQ(writer->status().matched_readers, 1) << "the frozen reader is still matched";
  reader.signal(SIGCONT);
  for (int i = 0; i < 5; ++i) ASSERT_NO_THROW(writer->write(map)) << "write " << i << " after the reader thawed";
  EXPECT_EQ(writer->status().written, 25u);
}

// ReaderOptions::on_data_available: a request answered on the thread that delivers it (take and
// write there, as the nmpc service does) reaches the requester, every time; once the reader's
// destruction has returned, no call comes any more although requests keep arriving.
TEST_P(DdsDelivery, RequestsAnsweredOnTheDeliveryThreadArriveAndStopWithTheReader) {
  const int domain_id = domains::kDataAvailable + GetParam();
  auto requester = participant(pair().writer, domain_id, "requester");
  auto answerer = participant(pair().reader, domain_id, "answerer");
  auto requests = requester->writer<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply);
  auto answers = requester->reader<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply);
  auto replies = answerer->writer<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply);
  std::atomic<Reader<NmpcRequest>*> incoming{nullptr};
  std::atomic<int> calls{0};
  ReaderOptions options;
  options.on_data_available = [&] {
    ++calls;
    Reader<NmpcRequest>* reader = incoming.load();
    if (reader == nullptr) return;
    NmpcRequest request;
    while (reader->take(request)) {
      NmpcSolution reply = sample<NmpcSolution>();
      reply.seq = request.seq;
      replies->write(reply);
    }
  };
  auto reader = answerer->reader<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply, {}, options);
  incoming = reader.get();
  // Matched on both sides of each link: a volatile request written before the answerer's reader
  // had matched its writer is not for that reader (seen once, Fast DDS → Cyclone).
  ASSERT_TRUE(requests->wait_for_readers(1, kMatchTimeout));
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout));
  ASSERT_TRUE(answers->wait_for_writers(1, kMatchTimeout));
  ASSERT_TRUE(replies->wait_for_readers(1, kMatchTimeout));
  NmpcRequest request = sample<NmpcRequest>();
  for (std::int64_t seq = 1; seq <= 20; ++seq) {
    request.seq = seq;
    requests->write(request);
    NmpcSolution reply;
    std::optional<std::int64_t> answered;
    const auto until = Clock::now() + kSampleTimeout;
    while (answers->take_within(reply, until - Clock::now()))
      if (reply.seq == seq) {
        answered = reply.seq;
        break;
      }
    ASSERT_EQ(answered, seq) << "request " << seq << " was not answered on the delivery thread";
  }

  std::atomic<bool> flooding{true};
  std::thread flood([&] {
    NmpcRequest more = sample<NmpcRequest>();
    for (std::int64_t seq = 100; flooding; ++seq) {
      more.seq = seq;
      requests->write(more);
      std::this_thread::sleep_for(milliseconds(1));
    }
  });
  std::this_thread::sleep_for(milliseconds(50));
  reader.reset();  // with deliveries coming
  const int calls_after_destruction = calls.load();
  std::this_thread::sleep_for(milliseconds(100));
  flooding = false;
  flood.join();
  EXPECT_EQ(calls.load(), calls_after_destruction) << "a delivery came after the reader was destroyed";
}

std::string pair_case_name(const ::testing::TestParamInfo<int>& info) {
  return pair_name(all_vendor_pairs()[static_cast<std::size_t>(info.param)]);
}

INSTANTIATE_TEST_SUITE_P(AllPairs, DdsDelivery, ::testing::Range(0, 4), pair_case_name);

}  // namespace
}  // namespace fg::dds::testing
