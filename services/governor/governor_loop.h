#pragma once
// The governor's loop: Algorithm 1 as the loop master. On every plant state it runs one step of the
// governed NMPC (the NMPC across DDS, with a deadline) and publishes the command and its status.
// The step runs where its inputs arrive: it begins on the thread that delivers the state, and ends
// on the one that delivers the NMPC's answer, or on the main thread when the deadline passes. No
// thread hands a sample to another on the way (each hand-over is a wake-up: docs/RESULTS.md).
// fg_governor's main() wires it to DDS; tests/unit/governor/governor_loop_test.cc to fakes.
#include "common/control/controller.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"
#include "services/common/map_owner.h"
#include "services/common/runtime.h"
#include "services/common/writer_filter.h"
#include "services/governor/dds_nmpc_client.h"
#include "services/governor/state_sequence.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::services {

namespace governor_loop_detail {

// Targets by the time they apply from; the one in force at t is the latest at or before t (the
// earliest before that, as the in-process simulator does).
class TargetSchedule {
 public:
  void add(const dds::TargetReference& target) { by_time_[target.requested_at_s] = from_vec3(target.r); }
  bool empty() const { return by_time_.empty(); }
  Eigen::Vector3d at(double t) const {
    auto it = by_time_.upper_bound(t + 1e-9);
    if (it == by_time_.begin()) return it->second;
    return std::prev(it)->second;
  }

 private:
  std::map<double, Eigen::Vector3d> by_time_;
};

// Every valid sample the reader holds, oldest first.
template <class T>
std::vector<T> take_all(dds::Reader<T>& reader) {
  std::vector<T> taken;
  T sample;
  while (reader.take(sample)) taken.push_back(std::move(sample));
  return taken;
}

// A sample and its writer (for MapOwner and WriterFilter).
template <class T>
struct Sourced {
  T sample;
  std::string writer;
};

template <class T>
std::vector<Sourced<T>> take_sourced(dds::Reader<T>& reader) {
  std::vector<Sourced<T>> taken;
  Sourced<T> s;
  dds::SampleInfo info;
  while (reader.take(s.sample, &info)) {
    s.writer = info.writer;
    taken.push_back(std::move(s));
  }
  return taken;
}

// The obstacle maps and targets that came since they were last taken.
struct Inputs {
  std::vector<Sourced<dds::ObstacleMap>> maps;
  std::vector<Sourced<dds::TargetReference>> targets;
};

}  // namespace governor_loop_detail

// Algorithm 1 driven by the samples' own delivery threads. One mutex orders the threads; no reader
// is called while it is held (Fast DDS holds a reader's own lock while it calls its listener, so a
// reader call under our lock could wait for a thread that waits for our lock): samples and the
// solutions reader's status are taken before it is locked.
class GovernorLoop {
  using Clock = std::chrono::steady_clock;
  template <class T>
  using Sourced = governor_loop_detail::Sourced<T>;
  using Inputs = governor_loop_detail::Inputs;
  using TargetSchedule = governor_loop_detail::TargetSchedule;

 public:
  struct Parts {
    control::Controller<Model>* controller = nullptr;
    DdsNmpcClient* client = nullptr;  // the NMPC's; unused by a controller that asks none
    dds::Reader<dds::PlantState>* states = nullptr;
    dds::Reader<dds::NmpcSolution>* solutions = nullptr;
    dds::Reader<dds::ObstacleMap>* maps = nullptr;
    dds::Reader<dds::TargetReference>* targets = nullptr;
    dds::Writer<dds::NmpcRequest>* requests = nullptr;
    dds::Writer<dds::ControlCommand>* commands = nullptr;
    dds::Writer<dds::GovernorStatus>* statuses = nullptr;
  };

  // States may skip at most kMaxStateGap steps (20 s at Ts = 50 ms); kResumeAfter states in a row
  // behind the last step resume the sequence (StateSequence).
  static constexpr std::int64_t kMaxStateGap = 400;
  static constexpr int kResumeAfter = 5;
  // Line 2 begins on the newest state of the first 100 ms of states, not on the first: a reader that
  // joins late may be handed older states of the writer's history first (Fast DDS 2.9 gave a
  // restarted governor states 1, 32 and 84 within 3 ms while the plant was at 84; started on state
  // 1, Algorithm 1 put v at the vehicle's position of 4 s before and fell back for the rest of the flight).
  static constexpr std::chrono::milliseconds kFirstStateSettle{100};
  static constexpr std::uint64_t kLoggedMapRefusals = 5;
  // `writers`: who wrote a sample, from the governor's discovery (maps: MapOwner; targets: WriterFilter).
  GovernorLoop(std::string vehicle_id, double collision_radius, double sample_time, MapOwner::WriterService writers)
      : vehicle_id_(std::move(vehicle_id)),
        map_(collision_radius),
        map_owner_(writers),
        target_writers_(dds::topics::kTarget, "fgctl", WriterFilter::Unnamed::kHold, writers),
        sequence_(sample_time, kMaxStateGap, kResumeAfter) {}

  // The governor's map, and its version (0 before the first): read under the loop's lock only.
  const geometry::ObstacleMap& map() const { return map_; }
  std::uint64_t map_version() const { return map_version_.value_or(0); }

  // The readers' on_data_available, from their creation on; they act between attach() and detach().
  void on_states();
  void on_solutions();

  void attach(const Parts& parts);
  // Waits for the callbacks in progress; after it returns none touches the parts (they may go).
  void detach();

  // The main thread's part: waits for the map, a target and (when `uses_nmpc`) the NMPC service,
  // then keeps the NMPC's deadline of each step until a stop is requested. Throws what a delivery
  // thread's step threw.
  void run(bool uses_nmpc);

  // Ends run() (as SIGINT/SIGTERM do) at its next wake.
  void stop();

  std::int64_t last_seq() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_seq_.value_or(-1);
  }
  std::uint64_t states_refused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return refused_;
  }
  std::uint64_t resumptions() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return resumed_;
  }
  // "reason N, ..." of the maps MapOwner refused; empty when none was.
  std::string map_refusals() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return refusal_list(map_owner_.refused());
  }
  std::uint64_t targets_refused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return target_writers_.refused();
  }
  // Samples held for their writer's discovery and dropped, the held list full (WriterFilter::hold).
  std::uint64_t held_dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return held_dropped_;
  }

 private:
  struct Step {
    std::int64_t seq = 0;
    Clock::time_point received;
    control::StepRecord record;
  };

  // A callback's body, run only while attached; what it throws (it must not throw into the
  // vendor's thread) stops the loop.
  template <class Body>
  void guarded(Body body) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!attached_) return;
      ++callbacks_;
    }
    std::optional<std::string> failure;
    try {
      body();
    } catch (const std::exception& e) {
      failure = std::string("in a DDS callback: ") + e.what();
    } catch (...) {
      failure = "in a DDS callback: an exception of unknown type";
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure && failure_.empty()) {
      failure_ = *failure;
      wake_.notify_one();
    }
    if (--callbacks_ == 0) idle_.notify_all();
  }

  Inputs take_inputs();
  // Under mutex_: kept for the next step (a step sees one map from begin() to finish()).
  void stash(Inputs in);
  // Under mutex_, between steps.
  void apply(const Inputs& in);

  // Before the first step: the map and a target are needed; the NMPC service is waited for a while
  // (a request sent before it matched would be lost), then the loop starts without it, on the fallback.
  void wait_for_start(bool uses_nmpc);
  bool nmpc_matched() const;

  // Under mutex_: a state taken.
  void on_state(const dds::PlantState& state, Clock::time_point received, const dds::ReaderStatus& solvers);

  // Under mutex_: a state that cannot be the plant's, counted and logged (the first few of each run
  // of them, then every 100th).
  void refuse(const dds::PlantState& state, const std::string& why);

  // Under mutex_: the latest state not yet stepped.
  void keep_waiting(const dds::PlantState& state, Clock::time_point received);

  // Under mutex_: the step's NMPC reply.
  void finish(const control::nmpc::NmpcReply<Model>& reply, const dds::ReaderStatus& solvers);

  // Under mutex_: the step's command, published with its status; then the state that came meanwhile.
  void complete(const Model::Input& u, const dds::ReaderStatus& solvers);

  const std::string vehicle_id_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;                          // the main thread's
  std::condition_variable idle_;                          // no callback in progress
  int callbacks_ = 0;                                     // in progress
  Clock::time_point wake_at_ = Clock::time_point::max();  // the main thread's next wake
  Parts parts_;
  bool attached_ = false;
  bool ready_ = false;
  std::atomic<bool> stopped_{false};  // stop()
  std::string failure_;               // what a delivery thread's step threw
  geometry::ObstacleMap map_;
  std::optional<std::uint64_t> map_version_;
  MapOwner map_owner_;
  std::vector<Sourced<dds::ObstacleMap>> unplaced_maps_;         // maps whose writer discovery has not named yet
  WriterFilter target_writers_;                                  // fgctl's mission only
  std::vector<Sourced<dds::TargetReference>> unplaced_targets_;  // targets whose writer discovery has not named yet
  std::uint64_t held_dropped_ = 0;
  TargetSchedule schedule_;
  Inputs stashed_;                          // maps and targets taken, for the next step
  std::optional<Step> step_;                // begun, not yet ended
  std::optional<dds::PlantState> waiting_;  // a state that came while a step was in flight, or before the start
  Clock::time_point waiting_received_;
  std::optional<std::int64_t> last_seq_;
  std::optional<Clock::time_point> first_due_;  // when line 2 may begin (kFirstStateSettle)
  dds::ControlCommand last_command_;
  StateSequence sequence_;
  std::uint64_t refused_ = 0, resumed_ = 0;  // states refused; resumptions behind a forged step
};

}  // namespace fg::services
