// The governor's NMPC client over fake DDS endpoints: a solver its vendor reports not alive (as
// after a cut link, before the vendor's liveliness comes back) is probed, and its answer is taken
// as proof of life; one that has just matched is waited for a grace before it counts as not alive.
#include "services/governor/dds_nmpc_client.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace fg::services {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// A solver behind fake endpoints: each request is answered ("did not converge", a valid answer)
// `answer_after` after it was written, unless it is held until released.
struct FakeSolver {
  std::mutex mutex;
  std::deque<std::pair<Clock::time_point, dds::NmpcSolution>> answers;  // when due, what
  std::optional<dds::NmpcSolution> held;
  std::chrono::milliseconds answer_after{0};
  bool hold_next = false;
  bool silent = false;  // answers nothing (a frozen solver, or one that died before answering)
  bool vendor_says_alive = false;
  int matched = 1;          // solution writers matched
  int unmatched_looks = 0;  // the next status() calls that report none matched, whatever `matched` says
  int requests = 0;

  void release() {
    std::lock_guard<std::mutex> lock(mutex);
    if (held) answers.emplace_back(Clock::now(), *held);
    held.reset();
  }
};

class RequestWriter final : public dds::detail::WriterBackend {
 public:
  explicit RequestWriter(FakeSolver& solver) : solver_(&solver) {}
  void write(const void* message) override {
    const auto& request = *static_cast<const dds::NmpcRequest*>(message);
    dds::NmpcSolution answer;
    answer.vehicle_id = request.vehicle_id;
    answer.seq = request.seq;
    answer.status = dds::SolverStatus::kIterationLimit;
    answer.reason = "did not converge";
    answer.map_version = request.map_version;
    std::lock_guard<std::mutex> lock(solver_->mutex);
    ++solver_->requests;
    if (solver_->matched == 0 || solver_->silent) return;  // no solver to read it, or none to answer
    if (solver_->hold_next) {
      solver_->held = answer;
      solver_->hold_next = false;
    } else {
      solver_->answers.emplace_back(Clock::now() + solver_->answer_after, answer);
    }
  }
  dds::WriterStatus status() const override { return {}; }
  bool wait_for_readers(int, std::chrono::nanoseconds) override { return true; }
  bool wait_for_acknowledgments(std::chrono::nanoseconds) override { return true; }

 private:
  FakeSolver* solver_;
};

class SolutionReader final : public dds::detail::ReaderBackend {
 public:
  explicit SolutionReader(FakeSolver& solver) : solver_(&solver) {}
  bool take(void* message, dds::SampleInfo*) override {
    std::lock_guard<std::mutex> lock(solver_->mutex);
    if (solver_->answers.empty() || solver_->answers.front().first > Clock::now()) return false;
    *static_cast<dds::NmpcSolution*>(message) = solver_->answers.front().second;
    solver_->answers.pop_front();
    return true;
  }
  bool wait(std::chrono::nanoseconds timeout) override {
    std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(timeout, 200us));
    return true;
  }
  dds::ReaderStatus status() const override {
    std::lock_guard<std::mutex> lock(solver_->mutex);
    dds::ReaderStatus s;
    s.matched_writers = solver_->unmatched_looks > 0 ? 0 : solver_->matched;
    solver_->unmatched_looks = std::max(0, solver_->unmatched_looks - 1);
    s.alive_writers = solver_->vendor_says_alive && s.matched_writers > 0 ? 1 : 0;
    return s;
  }
  bool wait_for_writers(int, std::chrono::nanoseconds) override { return true; }

 private:
  FakeSolver* solver_;
};

class DdsNmpcClientTest : public ::testing::Test {
 protected:
  Request request(std::int64_t seq, std::chrono::milliseconds budget) const {
    Request r;
    r.seq = seq;
    r.x = Model::State::Zero();
    r.v = Model::Reference::Zero();
    r.warm_start.states.assign(6, Model::State::Zero());
    r.warm_start.inputs.assign(5, Model::Input::Zero());
    r.deadline = Clock::now() + budget;
    return r;
  }

  model::PlanarQuadrotor plant_;
  Model model_{plant_, 0.05, 1};
  geometry::ObstacleMap map_{plant_.collision_radius()};
  FakeSolver solver_;
  dds::Writer<dds::NmpcRequest> requests_{std::make_unique<RequestWriter>(solver_)};
  dds::Reader<dds::NmpcSolution> solutions_{std::make_unique<SolutionReader>(solver_)};
  // Its solvers matched long ago: no grace for one just matched.
  DdsNmpcClient client_{model_, requests_, solutions_, "uav0", map_, [] { return std::uint64_t{1}; }, {}, 0ms};
  // With the grace the governor uses.
  DdsNmpcClient with_grace_{model_, requests_, solutions_, "uav0", map_, [] { return std::uint64_t{1}; }};
};

// Fast DDS reports a matched writer alive only once it has written or asserted its liveliness, so a
// solver that has just matched is not alive by its word. It is waited for as a live one (a solver
// waiting for its map, probed for 2 ms a step, would make the first steps of a lockstep run fall
// back).
TEST_F(DdsNmpcClientTest, ASolverJustMatchedIsWaitedForBeforeItsVendorReportsItAlive) {
  solver_.answer_after = 20ms;  // longer than the probe's window
  const Reply reply = with_grace_.solve(request(1, 5000ms));
  EXPECT_EQ(reply.reason, "did not converge");
  EXPECT_EQ(with_grace_.counters().solver_not_alive, 0u);
}

// Matched, silent, and still not reported alive a grace after it matched: not waited for the
// deadline; the next step only probes it.
TEST_F(DdsNmpcClientTest, ASolverStillNotAliveAGraceAfterItMatchedIsNotWaitedForTheDeadline) {
  solver_.silent = true;
  const auto started = Clock::now();
  const Reply reply = with_grace_.solve(request(1, 5000ms));
  EXPECT_LT(Clock::now() - started, 3000ms);  // not the 5 s deadline (a bound no load reaches)
  EXPECT_EQ(reply.reason, "the NMPC service went away (liveliness lost)");
  EXPECT_EQ(with_grace_.solve(request(2, 5000ms)).reason, "the NMPC service is not alive (liveliness lost)");
  EXPECT_EQ(with_grace_.counters().solver_not_alive, 2u);
  EXPECT_EQ(with_grace_.counters().timeouts, 0u);
}

// A solver that matches after the last one was lost (a restart) gets the grace again.
TEST_F(DdsNmpcClientTest, ASolverMatchingAfterALossIsWaitedFor) {
  solver_.silent = true;
  EXPECT_EQ(with_grace_.solve(request(1, 5000ms)).reason, "the NMPC service went away (liveliness lost)");
  solver_.silent = false;
  solver_.matched = 2;  // the restarted one, beside the lost one not yet unmatched
  solver_.answer_after = 20ms;
  EXPECT_EQ(with_grace_.solve(request(2, 5000ms)).reason, "did not converge");
  EXPECT_EQ(with_grace_.counters().solver_not_alive, 1u);
}

TEST_F(DdsNmpcClientTest, ASolverReportedAliveIsWaitedFor) {
  solver_.vendor_says_alive = true;
  solver_.answer_after = 20ms;
  const Reply reply = client_.solve(request(1, 5000ms));
  EXPECT_EQ(reply.reason, "did not converge");
  EXPECT_EQ(client_.counters().solver_not_alive, 0u);
}

TEST_F(DdsNmpcClientTest, ASolverReportedNotAliveIsProbedAndItsAnswerTaken) {
  const Reply reply = client_.solve(request(1, 5000ms));  // answers at once
  EXPECT_EQ(reply.reason, "did not converge");
  EXPECT_EQ(solver_.requests, 1);
  EXPECT_EQ(client_.counters().solver_not_alive, 0u);
}

TEST_F(DdsNmpcClientTest, ASilentSolverReportedNotAliveIsNotWaitedFor) {
  solver_.hold_next = true;
  const Reply reply = client_.solve(request(1, 5000ms));
  EXPECT_FALSE(reply.solved);
  EXPECT_EQ(reply.reason, "the NMPC service is not alive (liveliness lost)");
  EXPECT_EQ(solver_.requests, 1);  // the probe was written
  EXPECT_EQ(client_.counters().solver_not_alive, 1u);
  EXPECT_EQ(client_.counters().timeouts, 0u);
}

// A killed solver's writer is unmatched once its lease ended: no step waits the deadline for it,
// the last answer's proof of life over (else every step of a real-time run would time out at 15 ms
// once Cyclone dropped the killed nmpc's participant).
TEST_F(DdsNmpcClientTest, ASolverNoLongerMatchedIsNotWaitedFor) {
  solver_.vendor_says_alive = true;
  EXPECT_EQ(client_.solve(request(1, 5000ms)).reason, "did not converge");
  solver_.matched = 0;
  EXPECT_EQ(client_.solve(request(2, 5000ms)).reason, "the NMPC service went away (none matched)");
  std::this_thread::sleep_for(600ms);  // longer than an answer proves the solver alive
  const auto started = Clock::now();
  const Reply reply = client_.solve(request(3, 5000ms));
  EXPECT_LT(Clock::now() - started, 1000ms);  // not the 5 s deadline (a bound no load reaches)
  EXPECT_EQ(reply.reason, "the NMPC service is not alive (none matched)");
  EXPECT_EQ(client_.counters().solver_not_alive, 2u);
  EXPECT_EQ(client_.counters().timeouts, 0u);
}

// A solver that matches while it is probed is waited for as a live one.
TEST_F(DdsNmpcClientTest, ASolverMatchingDuringTheProbeIsWaitedFor) {
  solver_.vendor_says_alive = true;
  solver_.unmatched_looks = 1;  // unmatched as the step starts, matched when the probe ends
  solver_.answer_after = 20ms;  // later than a probe waits
  const Reply reply = client_.solve(request(1, 5000ms));
  EXPECT_EQ(reply.reason, "did not converge");
  EXPECT_EQ(client_.counters().solver_not_alive, 0u);
  EXPECT_EQ(client_.counters().timeouts, 0u);
}

// The vendor still says not alive, but the answer to the last probe came in (late): the solver is
// waited for as a live one, and this step's answer is taken.
TEST_F(DdsNmpcClientTest, ALateAnswerToAProbeIsProofOfLife) {
  solver_.hold_next = true;
  EXPECT_EQ(client_.solve(request(1, 5000ms)).reason, "the NMPC service is not alive (liveliness lost)");
  solver_.release();
  solver_.answer_after = 20ms;  // later than a probe waits
  const Reply reply = client_.solve(request(2, 5000ms));
  EXPECT_EQ(reply.reason, "did not converge");
  EXPECT_EQ(client_.counters().stale, 1u);
  EXPECT_EQ(client_.counters().solver_not_alive, 1u);
  // And the next step too, within the proof's lifetime.
  EXPECT_EQ(client_.solve(request(3, 5000ms)).reason, "did not converge");
}

// The split phase (the governor service's way): the answer is handed in by the caller, and time
// by on_time(). Before the deadline on_time() waits on; an answer taken after it is too late.
TEST_F(DdsNmpcClientTest, SplitPhaseEndsAtTheDeadlineAndTakesNoLaterAnswer) {
  solver_.vendor_says_alive = true;
  solver_.answer_after = 60ms;
  ASSERT_FALSE(client_.start(request(1, 20ms), solutions_.status()).has_value());
  EXPECT_TRUE(client_.in_flight());
  EXPECT_FALSE(client_.on_time(solutions_.status()).has_value());  // before the deadline
  std::this_thread::sleep_until(client_.next_check());
  const auto at_deadline = client_.on_time(solutions_.status());
  ASSERT_TRUE(at_deadline.has_value());
  EXPECT_EQ(at_deadline->reason.rfind("no NMPC solution within ", 0), 0u) << at_deadline->reason;
  EXPECT_FALSE(client_.in_flight());
  EXPECT_EQ(client_.counters().timeouts, 1u);
  dds::NmpcSolution answer;
  ASSERT_TRUE(solutions_.take_within(answer, 1s));  // request 1's, with none in flight
  EXPECT_FALSE(client_.on_answer(answer, solutions_.status()).has_value());
  EXPECT_EQ(client_.counters().stale, 1u);

  // The next request's answer is taken after its deadline: it ends the request, unused.
  ASSERT_FALSE(client_.start(request(2, 20ms), solutions_.status()).has_value());
  ASSERT_TRUE(solutions_.take_within(answer, 1s));
  ASSERT_EQ(answer.seq, 2);
  const auto late = client_.on_answer(answer, solutions_.status());
  ASSERT_TRUE(late.has_value());
  EXPECT_FALSE(late->solved);
  EXPECT_EQ(late->reason.rfind("no NMPC solution within ", 0), 0u) << late->reason;  // not the answer's
  EXPECT_EQ(client_.counters().timeouts, 2u);
  EXPECT_EQ(client_.counters().stale, 2u);
  EXPECT_FALSE(client_.in_flight());
}

// An answer in time ends the request with it; a replica's second answer is counted, not used.
TEST_F(DdsNmpcClientTest, SplitPhaseTakesTheFirstAnswerInTime) {
  solver_.vendor_says_alive = true;
  ASSERT_FALSE(client_.start(request(1, 5000ms), solutions_.status()).has_value());
  dds::NmpcSolution answer;
  ASSERT_TRUE(solutions_.take_within(answer, 1s));
  const auto reply = client_.on_answer(answer, solutions_.status());
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->reason, "did not converge");
  EXPECT_FALSE(client_.on_answer(answer, solutions_.status()).has_value());
  EXPECT_EQ(client_.counters().duplicates, 1u);
}

}  // namespace
}  // namespace fg::services
