#include "services/governor/governor_loop.h"

namespace fg::services {

void GovernorLoop::on_states() {
  guarded([&] {
    const std::vector<dds::PlantState> taken = governor_loop_detail::take_all(*parts_.states);
    if (taken.empty()) return;
    Inputs inputs = take_inputs();
    const dds::ReaderStatus solvers = parts_.solutions->status();
    const auto received = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    stash(std::move(inputs));
    for (const auto& s : taken) on_state(s, received, solvers);
  });
}

void GovernorLoop::on_solutions() {
  guarded([&] {
    const std::vector<dds::NmpcSolution> answers = governor_loop_detail::take_all(*parts_.solutions);
    if (answers.empty()) return;
    const dds::ReaderStatus solvers = parts_.solutions->status();
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& a : answers)
      if (auto reply = parts_.client->on_answer(a, solvers); reply && step_) finish(*reply, solvers);
  });
}

void GovernorLoop::attach(const Parts& parts) {
  std::lock_guard<std::mutex> lock(mutex_);
  parts_ = parts;
  attached_ = true;
}

void GovernorLoop::detach() {
  std::unique_lock<std::mutex> lock(mutex_);
  attached_ = false;
  idle_.wait(lock, [&] { return callbacks_ == 0; });
}

void GovernorLoop::run(bool uses_nmpc) {
  wait_for_start(uses_nmpc);
  on_states();
  while (!stop_requested() && !stopped_) {
    const dds::ReaderStatus solvers = parts_.solutions->status();
    std::unique_lock<std::mutex> lock(mutex_);
    if (!failure_.empty()) throw std::runtime_error(failure_);
    // The deadline ends the step even when a delivery thread has just taken an answer and waits
    // for the lock: that answer comes too late for this step (and proves the solver alive).
    if (step_ && parts_.client->in_flight())
      if (auto reply = parts_.client->on_time(solvers)) finish(*reply, solvers);
    if (first_due_ && !last_seq_ && !step_ && waiting_ && Clock::now() >= *first_due_) {  // line 2's state
      const dds::PlantState first = *waiting_;
      waiting_.reset();
      on_state(first, waiting_received_, solvers);
    }
    wake_at_ = parts_.client->in_flight() ? parts_.client->next_check() : Clock::now() + std::chrono::milliseconds(100);
    if (first_due_ && !last_seq_) wake_at_ = std::min(wake_at_, *first_due_);
    wake_.wait_until(lock, wake_at_);
  }
}

void GovernorLoop::stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  stopped_ = true;
  wake_.notify_one();
}

GovernorLoop::Inputs GovernorLoop::take_inputs() {
  return {governor_loop_detail::take_sourced(*parts_.maps), governor_loop_detail::take_sourced(*parts_.targets)};
}

void GovernorLoop::stash(Inputs in) {
  for (auto& m : in.maps) stashed_.maps.push_back(std::move(m));
  for (auto& t : in.targets) stashed_.targets.push_back(std::move(t));
}

void GovernorLoop::apply(const Inputs& in) {
  std::vector<Sourced<dds::ObstacleMap>> maps = std::move(unplaced_maps_);
  unplaced_maps_.clear();
  maps.insert(maps.end(), in.maps.begin(), in.maps.end());
  for (const auto& [m, writer] : maps) {
    std::string why;
    const MapOwner::Verdict verdict = map_owner_.place(writer, m.version, &why);
    if (verdict == MapOwner::Verdict::kWait &&
        WriterFilter::hold(unplaced_maps_, {m, writer}))  // writer not yet discovered
      ++held_dropped_;
    if (verdict == MapOwner::Verdict::kRefused && map_owner_.refused_total() <= kLoggedMapRefusals)
      FG_LOG_WARN("obstacle map refused (%s)%s", why.c_str(),
                  map_owner_.refused_total() == kLoggedMapRefusals ? "; further refusals are only counted" : "");
    if (verdict != MapOwner::Verdict::kTake) continue;
    try {
      map_ = map_from(m);
      map_version_ = m.version;
      // What perception has seen all of: the known region of the DSM (none for the whole world).
      parts_.controller->set_known_region(from_vec3(m.sensed_at), m.sensing_radius);
      FG_LOG_INFO("obstacle map v%llu: %d obstacles", static_cast<unsigned long long>(m.version), map_.size());
    } catch (const ConversionError& e) {
      FG_LOG_WARN("obstacle map rejected: %s", e.what());
    }
  }
  std::vector<Sourced<dds::TargetReference>> targets = std::move(unplaced_targets_);
  unplaced_targets_.clear();
  targets.insert(targets.end(), in.targets.begin(), in.targets.end());
  for (const auto& [t, writer] : targets) {
    const WriterFilter::Verdict verdict = target_writers_.place(writer, "target " + std::to_string(t.seq));
    if (verdict == WriterFilter::Verdict::kWait && WriterFilter::hold(unplaced_targets_, {t, writer})) ++held_dropped_;
    if (verdict != WriterFilter::Verdict::kTake) continue;
    schedule_.add(t);
    FG_LOG_INFO("target %lld: [%.3f, %.3f] from t = %.2f s", static_cast<long long>(t.seq), t.r[0], t.r[1],
                t.requested_at_s);
  }
}

void GovernorLoop::wait_for_start(bool uses_nmpc) {
  const auto started = Clock::now();
  auto warned = started;
  bool nmpc_waited = !uses_nmpc;
  while (!stop_requested() && !stopped_) {
    Inputs inputs = take_inputs();
    const dds::ReaderStatus solvers = parts_.solutions->status();
    if (!nmpc_waited) {
      nmpc_waited = nmpc_matched() || Clock::now() - started > std::chrono::seconds(10);
      if (nmpc_waited && Clock::now() - started > std::chrono::seconds(10) && !nmpc_matched())
        FG_LOG_WARN("no NMPC service after 10 s: starting on the fallback of Algorithm 1");
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!failure_.empty()) throw std::runtime_error(failure_);
      stash(std::move(inputs));  // with what the states' callbacks took meanwhile
      apply(stashed_);
      stashed_ = {};
      if (map_version_ && !schedule_.empty() && nmpc_waited) {
        ready_ = true;
        if (waiting_) {  // the latest state that came before the start; its step begins now (the
                         // wait for the inputs is the start's, not the step's)
          const dds::PlantState first = *waiting_;
          waiting_.reset();
          on_state(first, Clock::now(), solvers);
        }
        return;
      }
    }
    if (Clock::now() - warned > std::chrono::seconds(5)) {
      std::lock_guard<std::mutex> lock(mutex_);
      FG_LOG_WARN("still waiting for %s", !map_version_       ? "fg/perception/obstacles"
                                          : schedule_.empty() ? "fg/mission/target"
                                                              : "the NMPC service");
      warned = Clock::now();
    }
    parts_.maps->wait(std::chrono::milliseconds(20));
  }
}

bool GovernorLoop::nmpc_matched() const {
  return parts_.requests->status().matched_readers > 0 && parts_.solutions->status().matched_writers > 0;
}

void GovernorLoop::on_state(const dds::PlantState& state, Clock::time_point received,
                            const dds::ReaderStatus& solvers) {
  std::string why;
  if (!sequence_.plausible(state.seq, state.sim_time_s, &why)) return refuse(state, why);
  if (!ready_) {  // kept until the start; the plant asks again meanwhile
    keep_waiting(state, received);
    return;
  }
  const StateSequence::Verdict verdict =
      sequence_.place(state.seq, step_ ? std::optional(step_->seq) : last_seq_, &why);
  switch (verdict) {
    case StateSequence::Verdict::kRefused:
      return refuse(state, why);
    case StateSequence::Verdict::kOld:
      return;
    case StateSequence::Verdict::kRepeat:
      if (!step_) parts_.commands->write(last_command_);  // the plant asked again
      return;
    case StateSequence::Verdict::kResume:
    case StateSequence::Verdict::kStep:
      break;
  }
  if (step_) {  // a later state than the step's, or the plant's behind a forged one: once the step ends
    if (verdict == StateSequence::Verdict::kStep) keep_waiting(state, received);
    return;
  }
  if (!last_seq_ && verdict == StateSequence::Verdict::kStep) {  // the first step: after the settle, on the newest
    if (!first_due_) {
      first_due_ = Clock::now() + kFirstStateSettle;
      wake_.notify_one();
    }
    if (Clock::now() < *first_due_ || (waiting_ && waiting_->seq > state.seq)) {
      keep_waiting(state, received);
      return;
    }
  }
  Model::State x;
  try {
    x = state_from(state.x, "plant state x");
  } catch (const ConversionError& e) {
    FG_LOG_WARN("state %lld rejected: %s", static_cast<long long>(state.seq), e.what());
    return;
  }
  apply(stashed_);
  stashed_ = {};
  if (verdict == StateSequence::Verdict::kResume) {
    FG_LOG_WARN("state %lld: %s; Algorithm 1 starts again from it", static_cast<long long>(state.seq), why.c_str());
    sequence_.resumed();
    ++resumed_;
    parts_.controller->reset(x);  // line 2: what the forged step left is not trusted
  } else if (!last_seq_) {
    parts_.controller->reset(x);  // line 2 (also after a restart in the middle of a run)
  } else if (state.seq != *last_seq_ + 1)
    FG_LOG_WARN("states %lld..%lld were not seen", static_cast<long long>(*last_seq_ + 1),
                static_cast<long long>(state.seq - 1));
  step_.emplace();
  step_->seq = state.seq;
  step_->received = received;
  control::StepStart<Model> start =
      parts_.controller->begin(static_cast<int>(state.seq), x, schedule_.at(state.sim_time_s), step_->record);
  if (!start.request) return complete(start.input, solvers);
  if (auto reply = parts_.client->start(*start.request, solvers)) return finish(*reply, solvers);
  if (parts_.client->next_check() < wake_at_) wake_.notify_one();  // this deadline comes before the main thread's wake
}

void GovernorLoop::refuse(const dds::PlantState& state, const std::string& why) {
  ++refused_;
  if (refused_ <= 5 || refused_ % 100 == 0)
    FG_LOG_WARN("state %lld refused (%llu so far): %s", static_cast<long long>(state.seq),
                static_cast<unsigned long long>(refused_), why.c_str());
}

void GovernorLoop::keep_waiting(const dds::PlantState& state, Clock::time_point received) {
  if (waiting_ && waiting_->seq >= state.seq) return;
  waiting_ = state;
  waiting_received_ = received;
}

void GovernorLoop::finish(const control::nmpc::NmpcReply<Model>& reply, const dds::ReaderStatus& solvers) {
  complete(parts_.controller->finish(reply, step_->record), solvers);
}

void GovernorLoop::complete(const Model::Input& u, const dds::ReaderStatus& solvers) {
  const control::StepRecord& record = step_->record;
  last_command_.vehicle_id = vehicle_id_;
  last_command_.seq = step_->seq;
  last_command_.u = to_vector(u);
  last_command_.v = to_vec3(record.v);
  last_command_.source = to_message(record.source);
  if (const Trajectory* backup = parts_.controller->backup())
    flatten(*backup, &last_command_.backup_states, &last_command_.backup_inputs);
  parts_.commands->write(last_command_);
  last_seq_ = step_->seq;
  dds::GovernorStatus status = to_message(record, vehicle_id_);
  status.nmpc_time_s = parts_.client->last_solver_seconds();
  status.transport_time_s = std::max(0.0, parts_.client->last_wait_seconds() - parts_.client->last_solver_seconds());
  status.total_time_s = std::chrono::duration<double>(Clock::now() - step_->received).count();
  parts_.statuses->write(status);
  if (record.decision != control::Decision::kApplied && record.decision != control::Decision::kHeld)
    FG_LOG_DEBUG("step %lld: %s (%s)", static_cast<long long>(step_->seq), control::decision_name(record.decision),
                 record.reason.c_str());
  step_.reset();
  if (waiting_) {
    const dds::PlantState next = *waiting_;
    waiting_.reset();
    on_state(next, waiting_received_, solvers);
  }
}

}  // namespace fg::services
