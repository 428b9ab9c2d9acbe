#include "services/nmpc/nmpc_service.h"

#include "services/common/convert.h"
#include "services/common/runtime.h"

#include <algorithm>

namespace fg::services {

using namespace std::chrono_literals;

control::nmpc::InProcessNmpcClient<Model>& SolverPool::client(int horizon) {
  auto& entry = entries_[horizon];
  if (!entry.stack) {
    entry.stack = std::make_unique<ControlStack>(*scenario_, horizon);
    entry.client =
        std::make_unique<control::nmpc::InProcessNmpcClient<Model>>(entry.stack->ocp, entry.stack->sqp, *map_);
    FG_LOG_INFO("OCP for N = %d built", horizon);
  }
  return *entry.client;
}

void MapHistory::add(const dds::ObstacleMap& m) {
  by_version_[m.version] = m;
  while (by_version_.size() > kKept) by_version_.erase(by_version_.begin());
}

const dds::ObstacleMap* MapHistory::find(std::uint64_t version) const {
  const auto it = by_version_.find(version);
  return it == by_version_.end() ? nullptr : &it->second;
}

NmpcService::NmpcService(const config::LoadedScenario& scenario, std::string vehicle_id,
                         MapOwner::WriterService writers, AnswerFaults& faults)
    : scenario_(&scenario),
      vehicle_id_(std::move(vehicle_id)),
      faults_(&faults),
      map_(scenario.vehicle.collision_radius),
      map_owner_(std::move(writers)),
      pool_(scenario, map_),
      faults_stack_(faults.enabled() ? std::make_unique<ControlStack>(scenario, 1) : nullptr) {}

void NmpcService::attach(dds::Reader<dds::ObstacleMap>& maps, dds::Reader<dds::NmpcRequest>& requests,
                         dds::Writer<dds::NmpcSolution>& solutions) {
  {
    std::unique_lock<std::shared_mutex> whole(whole_);
    maps_ = &maps;
    requests_ = &requests;
    solutions_ = &solutions;
    attached_ = true;
  }
  on_maps();
  on_requests();
}

void NmpcService::detach() {
  std::unique_lock<std::shared_mutex> whole(whole_);
  attached_ = false;
}

void NmpcService::serve_expired() {
  guarded([this] {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto until = waiting_.empty() ? Clock::now() + 100ms : std::min(Clock::now() + 100ms, earliest_give_up());
    waiting_changed_.wait_until(lock, until);
    place_maps({});  // those whose writer discovery had not named yet
    serve_waiting(true);
  });
}

void NmpcService::report() {
  guarded([this] {
    std::lock_guard<std::mutex> lock(mutex_);
    FG_LOG_INFO("stopped: %llu requests answered, %llu solved, %llu refused, %llu samples rejected at the boundary",
                static_cast<unsigned long long>(answered_.load()), static_cast<unsigned long long>(solved_),
                static_cast<unsigned long long>(refused_),
                static_cast<unsigned long long>(requests_->status().rejected));
    if (const std::string refused = refusal_list(map_owner_.refused()); !refused.empty())
      FG_LOG_WARN("obstacle maps refused (not the vehicle's perception's, or versions that do not go forward): %s",
                  refused.c_str());
    if (held_dropped_ > 0)
      FG_LOG_WARN("%llu maps of writers not yet discovered dropped (more than %zu held at once)",
                  static_cast<unsigned long long>(held_dropped_), WriterFilter::kMaxHeld);
    log_other_runs({{dds::topics::kNmpcRequest, requests_->status()}, {dds::topics::kObstacles, maps_->status()}});
  });
}

void NmpcService::take_maps() {
  std::vector<Placed> taken;
  dds::ObstacleMap m;
  dds::SampleInfo info;
  while (maps_->take(m, &info)) taken.emplace_back(std::move(m), info.writer);
  std::lock_guard<std::mutex> lock(mutex_);
  place_maps(std::move(taken));
}

void NmpcService::place_maps(std::vector<Placed> taken) {
  std::vector<Placed> maps = std::move(unplaced_maps_);
  unplaced_maps_.clear();
  for (auto& t : taken) maps.push_back(std::move(t));
  bool added = false;
  for (auto& [map, writer] : maps) {
    std::string why;
    const MapOwner::Verdict verdict = map_owner_.place(writer, map.version, &why);
    if (verdict == MapOwner::Verdict::kWait && WriterFilter::hold(unplaced_maps_, {std::move(map), std::move(writer)}))
      ++held_dropped_;
    if (verdict == MapOwner::Verdict::kRefused && map_owner_.refused_total() <= kLoggedMapRefusals)
      FG_LOG_WARN("obstacle map refused (%s)", why.c_str());
    if (verdict != MapOwner::Verdict::kTake) continue;
    try {
      map_from(map);
      history_.add(map);
      added = true;
      FG_LOG_INFO("obstacle map v%llu: %zu obstacles", static_cast<unsigned long long>(map.version),
                  map.obstacles.size());
    } catch (const ConversionError& e) {
      FG_LOG_WARN("obstacle map rejected: %s", e.what());
    }
  }
  if (added) serve_waiting(false);
}

void NmpcService::take_requests() {
  dds::NmpcRequest request;
  while (requests_->take(request)) {
    const auto received = Clock::now();
    const auto deadline =
        received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(request.deadline_s));
    std::lock_guard<std::mutex> lock(mutex_);
    if (map_missing(request)) {  // made with a newer map than ours: wait for it, within half the time granted
      waiting_.push_back({request, received, deadline});
      waiting_changed_.notify_one();
      continue;
    }
    answer(request, deadline);
  }
}

bool NmpcService::map_missing(const dds::NmpcRequest& request) const {
  return !history_.find(request.map_version) && request.map_version > history_.newest();
}

void NmpcService::serve_waiting(bool expired_too) {
  const auto now = Clock::now();
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    if (map_missing(it->request) && !(expired_too && now >= it->give_up())) {
      ++it;
      continue;
    }
    const Waiting w = *it;
    it = waiting_.erase(it);
    answer(w.request, w.deadline);
  }
}

NmpcService::Clock::time_point NmpcService::earliest_give_up() const {
  Clock::time_point t = Clock::time_point::max();
  for (const auto& w : waiting_) t = std::min(t, w.give_up());
  return t;
}

void NmpcService::use_map(std::uint64_t wanted) {
  const dds::ObstacleMap* m = history_.find(wanted);
  if (!m) m = history_.find(history_.newest());
  if (m && m->version != map_version_) {
    map_ = map_from(*m);
    map_version_ = m->version;
  }
}

void NmpcService::answer(const dds::NmpcRequest& request, Clock::time_point deadline) {
  use_map(request.map_version);
  dds::NmpcSolution answer;
  try {
    Request r = request_from(request);
    r.deadline = deadline;
    const Reply reply = pool_.client(r.warm_start.horizon()).solve(r);
    answer = to_message(reply, vehicle_id_, request.seq, map_version_, r.warm_start.horizon());
    if (reply.solved) ++solved_;
  } catch (const ConversionError& e) {
    ++refused_;
    answer.vehicle_id = vehicle_id_;
    answer.seq = request.seq;
    answer.status = dds::SolverStatus::kRejected;
    answer.reason = std::string("request refused: ") + e.what();
    answer.map_version = map_version_;
    FG_LOG_WARN("request %lld refused: %s", static_cast<long long>(request.seq), e.what());
  }
  if (faults_->active_at(static_cast<double>(request.seq) * scenario_->governor.sample_time)) {
    if (faults_->drop()) {
      FG_LOG_INFO("injected: answer %lld dropped", static_cast<long long>(request.seq));
      return;
    }
    if (const std::string how = faults_->corrupt(&answer, faults_stack_->model, faults_stack_->law, map_); !how.empty())
      FG_LOG_INFO("injected: answer %lld corrupted (%s)", static_cast<long long>(request.seq), how.c_str());
    if (const auto latency = faults_->latency(); latency.count() > 0) {
      late_.post(Clock::now() + latency, std::move(answer));
      return;
    }
  }
  write(answer);
}

void NmpcService::write(const dds::NmpcSolution& answer) {
  try {
    solutions_->write(answer);
  } catch (const dds::DdsError& e) {  // an injected NaN: the DDS boundary refuses it
    FG_LOG_INFO("answer %lld not sent: %s", static_cast<long long>(answer.seq), e.what());
    return;
  }
  ++answered_;
}

}  // namespace fg::services
