#pragma once
// The NMPC service's solver: answers each fg/nmpc/request with the OCP's solution on
// fg/nmpc/solution, using the obstacle map version the request names (it keeps the recent ones; a
// newer one is waited for) and saying which version it used. Its answer faults (answer_faults.h,
// off unless asked for) make it a faulty solver.
#include "common/control/nmpc/nmpc_client.h"
#include "common/dds/participant.h"
#include "services/common/control_stack.h"
#include "services/common/map_owner.h"
#include "services/common/runtime.h"
#include "services/nmpc/answer_faults.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

namespace fg::services {

// One OCP and solver per horizon asked for (the OCP's size is fixed by N), all reading one map
// object whose contents change with each new version.
class SolverPool {
 public:
  SolverPool(const config::LoadedScenario& scenario, const geometry::ObstacleMap& map)
      : scenario_(&scenario), map_(&map) {}
  control::nmpc::InProcessNmpcClient<Model>& client(int horizon);

 private:
  struct Entry {
    std::unique_ptr<ControlStack> stack;
    std::unique_ptr<control::nmpc::InProcessNmpcClient<Model>> client;
  };
  const config::LoadedScenario* scenario_;
  const geometry::ObstacleMap* map_;
  std::map<int, Entry> entries_;
};

// The obstacle maps received, by version: the last kKept of them.
class MapHistory {
 public:
  static constexpr std::size_t kKept = 16;
  void add(const dds::ObstacleMap& m);
  std::uint64_t newest() const { return by_version_.empty() ? 0 : by_version_.rbegin()->first; }
  const dds::ObstacleMap* find(std::uint64_t version) const;

 private:
  std::map<std::uint64_t, dds::ObstacleMap> by_version_;
};

// The service's state and its two input paths. Requests are answered on the DDS receive thread
// that delivers them (the readers' on_data_available calls on_requests): take, solve, write, with
// no hand-over to a thread of the service's own. A request naming a map not yet received waits for
// it, at most half the time granted; the main thread (serve_expired) answers it when that time is
// up, with the newest map. An injected latency never holds the delivery thread: LateAnswers writes
// those answers when due. Maps are taken only from the vehicle's perception (MapOwner). Locks: a
// delivery may hold its reader's vendor lock, then takes mutex_; mutex_ is never held while taking
// from a reader, so the two are never taken in the other order.
class NmpcService {
 public:
  static constexpr std::uint64_t kLoggedMapRefusals = 5;
  NmpcService(const config::LoadedScenario& scenario, std::string vehicle_id, MapOwner::WriterService writers,
              AnswerFaults& faults);
  ~NmpcService() { detach(); }
  NmpcService(const NmpcService&) = delete;
  NmpcService& operator=(const NmpcService&) = delete;

  // The endpoints, which must outlive the service; takes what came before (a delivery before
  // attach() leaves its samples for it).
  void attach(dds::Reader<dds::ObstacleMap>& maps, dds::Reader<dds::NmpcRequest>& requests,
              dds::Writer<dds::NmpcSolution>& solutions);
  // Waits for the deliveries in progress and turns away those to come.
  void detach();
  // The readers' on_data_available.
  void on_maps() {
    guarded([this] { take_maps(); });
  }
  void on_requests() {
    guarded([this] { take_requests(); });
  }

  // The main thread's part: the requests waiting for a map whose time is up are answered with the
  // newest one; returns within 100 ms or at the next such time.
  void serve_expired();
  // The counts so far, logged: answered, solved, refused, rejected at the boundary, maps refused.
  void report();

  std::uint64_t answered() const { return answered_.load(); }

 private:
  using Clock = std::chrono::steady_clock;
  using Placed = std::pair<dds::ObstacleMap, std::string>;  // a map and its writer
  struct Waiting {
    dds::NmpcRequest request;
    Clock::time_point received, deadline;
    Clock::time_point give_up() const { return received + (deadline - received) / 2; }
  };

  // Runs `work` while the service is attached; never lets an exception out into the vendor's thread.
  template <class Work>
  void guarded(const Work& work) {
    std::shared_lock<std::shared_mutex> whole(whole_);
    if (!attached_) return;
    try {
      work();
    } catch (const std::exception& e) {
      FG_LOG_WARN("while answering: %s", e.what());
    }
  }

  void take_maps();
  void take_requests();
  // Under mutex_ from here on.
  void place_maps(
      std::vector<Placed> taken);  // each map, after those still unplaced, through MapOwner into the history
  bool map_missing(const dds::NmpcRequest& request) const;
  void serve_waiting(bool expired_too);  // those whose map has come, and (expired_too) whose time to wait is up
  Clock::time_point earliest_give_up() const;
  void use_map(std::uint64_t wanted);  // the map the request names if it is known, else the newest known
  void answer(const dds::NmpcRequest& request, Clock::time_point deadline);
  void write(const dds::NmpcSolution& answer);  // on the delivery thread or the late answers' (not under mutex_)

  const config::LoadedScenario* scenario_;
  const std::string vehicle_id_;
  AnswerFaults* faults_;
  std::mutex mutex_;  // the members below up to the endpoints, between the deliveries and the main thread
  std::condition_variable waiting_changed_;
  geometry::ObstacleMap map_;  // the version map_version_ names
  std::uint64_t map_version_ = 0;
  MapOwner map_owner_;
  std::vector<Placed> unplaced_maps_;  // writer not yet discovered
  std::uint64_t held_dropped_ = 0;
  MapHistory history_;
  SolverPool pool_;
  const std::unique_ptr<ControlStack> faults_stack_;  // the model and PSC a "collide" corruption rolls out with
  std::deque<Waiting> waiting_;
  std::uint64_t solved_ = 0, refused_ = 0;
  std::atomic<std::uint64_t> answered_{0};
  std::shared_mutex whole_;  // shared by each delivery, held alone by attach() and detach()
  bool attached_ = false;    // under whole_
  dds::Reader<dds::ObstacleMap>* maps_ = nullptr;
  dds::Reader<dds::NmpcRequest>* requests_ = nullptr;
  dds::Writer<dds::NmpcSolution>* solutions_ = nullptr;
  LateAnswers late_{[this](const dds::NmpcSolution& answer) { write(answer); }};  // injected latency; first to go
};

}  // namespace fg::services
