#include "services/plant_sim/plant_loops.h"

#include "common/control/simulation.h"
#include "services/common/convert.h"
#include "services/common/runtime.h"

#include <algorithm>
#include <set>
#include <thread>

namespace fg::services {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

// After the readers matched: how long state 0 is written again until every reader acknowledged it.
constexpr std::chrono::seconds kStartAcknowledged(10);

model::PlanarQuadrotorParameters truth_of(const config::LoadedScenario& scenario, double mass_scale) {
  model::PlanarQuadrotorParameters p = scenario.vehicle;
  p.mass *= mass_scale;
  return p;
}

// A command's input through the gate: false when its writer is refused (logged by the filter).
// Throws ConversionError when its values are not an input.
bool admitted(const CommandGate& gate, const dds::ControlCommand& command, const dds::SampleInfo& info,
              Model::Input* u) {
  if (!gate.writers->accepts(info.writer, "command " + std::to_string(command.seq))) return false;
  *u = gate.limits->apply(command.seq, input_from(command.u, "command u"));
  return true;
}

// Until every reader has acknowledged every state (true), `within` at most or a stop; `each`
// before every wait of `slice`.
bool acknowledged_within(dds::Writer<dds::PlantState>& states, Clock::duration within, Clock::duration slice,
                         const std::function<void()>& each) {
  for (const auto give_up = Clock::now() + within; Clock::now() < give_up && !stop_requested();) {
    each();
    if (states.wait_for_acknowledgments(slice)) return true;
  }
  return false;
}

}  // namespace

SimulatedPlant::SimulatedPlant(const config::LoadedScenario& scenario, const Options& options)
    : scenario_(&scenario),
      options_(options),
      vehicle_(truth_of(scenario, options.mass_scale)),
      fine_(vehicle_, scenario.governor.sample_time / scenario.plant_substeps, 1),
      hover_(vehicle_.equilibrium_input(vehicle_.reference_of_state(scenario.initial_state))),
      x_(scenario.initial_state),
      applied_(hover_),
      noise_source_(options.seed),
      noise_(0.0, options.process_noise > 0.0 ? options.process_noise : 1.0) {}

bool SimulatedPlant::step(const Model::Input& u) {
  // The plant (26) over one sample: plant_substeps RK4 substeps under the zero-order hold of u.
  x_ = control::integrate_sample<Model>(fine_, scenario_->plant_substeps, x_, u, nullptr);
  if (options_.process_noise > 0.0)
    for (int i = Model::kStates / 2; i < Model::kStates; ++i) x_(i) += noise_(noise_source_);
  applied_ = u;
  return x_.allFinite();
}

dds::PlantState SimulatedPlant::state_message(const std::string& vehicle_id, int k) const {
  dds::PlantState m;
  m.vehicle_id = vehicle_id;
  m.seq = k;
  m.sim_time_s = k * scenario_->governor.sample_time;
  m.x = to_vector(x_);
  m.u_applied = to_vector(applied_);
  return m;
}

void LockstepLoop::on_commands() {
  dds::Reader<dds::ControlCommand>* reader = commands_.load();
  if (!reader) return;
  dds::ControlCommand command;
  dds::SampleInfo info;
  while (reader->take(command, &info)) {
    std::lock_guard<std::mutex> lock(mutex_);
    Model::Input u;
    try {
      if (!admitted(gate_, command, info, &u)) continue;
    } catch (const ConversionError& e) {
      FG_LOG_WARN("command %lld rejected: %s", static_cast<long long>(command.seq), e.what());
      continue;
    }
    if (command.seq != k_ || over()) continue;  // older ones, and repeats, are dropped
    gate_.failsafe->commanded(command);
    advance(u);
  }
}

void LockstepLoop::attach(dds::Reader<dds::ControlCommand>& commands) {
  commands_.store(&commands);
  on_commands();  // what came during the reader's creation
}

bool LockstepLoop::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (k_ == 0) publish(0);  // else command 0 came with attach(), in answer to the start's state 0
  while (!over() && !stop_requested()) {
    const auto timeout = k_ == 0 ? start_timeout_ : command_timeout_;
    const auto give_up = step_started_ + timeout;
    const auto ask_again = last_asked_ + kAskAgain;
    const auto now = Clock::now();
    if (now >= give_up) {
      ++failsafes_;
      FG_LOG_WARN("no command for step %d within %lld ms: failsafe %s", k_, static_cast<long long>(timeout.count()),
                  gate_.failsafe->name());
      advance(gate_.failsafe->input(k_, held_));
    } else if (now >= ask_again) {
      steps_.publish(k_);
      last_asked_ = now;
    } else {
      changed_.wait_until(lock, std::min(give_up, ask_again), [&] { return over(); });
    }
  }
  return !failed_;
}

std::uint64_t LockstepLoop::failsafes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failsafes_;
}

void LockstepLoop::advance(const Model::Input& u) {
  held_ = u;
  if (!steps_.integrate(u)) {
    FG_LOG_ERROR("the state is no longer finite at step %d", k_ + 1);
    failed_ = true;
  } else {
    publish(++k_);
  }
  if (over()) changed_.notify_all();
}

void LockstepLoop::publish(int k) {
  steps_.publish(k);
  step_started_ = last_asked_ = Clock::now();
}

bool RealtimeLoop::command_for(int k, Clock::time_point until, Model::Input* u) {
  dds::ControlCommand command;
  dds::SampleInfo info;
  while (commands_->take_within(command, std::max<Clock::duration>(until - Clock::now(), 0ns), &info)) {
    if (command.seq != k) continue;  // older ones are dropped
    try {
      if (!admitted(gate_, command, info, u)) continue;
    } catch (const ConversionError& e) {
      FG_LOG_WARN("command %d rejected: %s", k, e.what());
      continue;
    }
    gate_.failsafe->commanded(command);
    return true;
  }
  return false;
}

bool RealtimeLoop::first_command(Model::Input* u) {
  for (const auto give_up = Clock::now() + start_timeout_; !stop_requested();) {
    const auto now = Clock::now();
    if (now >= give_up) return false;
    if (command_for(0, std::min(give_up, now + kAskAgain), u)) return true;
    steps_.publish(0);
  }
  return false;
}

bool RealtimeLoop::run(const Model::Input& first_input) {
  Model::Input held = first_input;
  auto tick = Clock::now();
  auto last_command_at = tick;
  for (int k = 0; k <= last_step_ && !stop_requested(); ++k) {
    steps_.publish(k);
    if (k == last_step_) break;
    Model::Input u;
    bool commanded = false;
    if (k == 0) {
      commanded = first_command(&u);
      tick = Clock::now() + period_;
    } else {
      tick += period_;
      commanded = command_for(k, tick, &u);
    }
    if (commanded) {
      held = u;
      last_command_at = Clock::now();
    } else if (Clock::now() - last_command_at >= command_timeout_) {
      held = gate_.failsafe->input(k, held);
      ++failsafes_;
    } else {
      held = gate_.failsafe->late(k, held);
      ++late_;
    }
    std::this_thread::sleep_until(tick);
    if (!steps_.integrate(held)) {
      FG_LOG_ERROR("the state is no longer finite at step %d", k + 1);
      return false;
    }
  }
  return true;
}

void wait_for_state_readers(dds::Participant& participant, std::uint64_t run_id, dds::Writer<dds::PlantState>& states,
                            int readers_expected, std::chrono::milliseconds start_timeout,
                            const std::function<void()>& publish_state_0) {
  // Discovery across vendors can take seconds: a state published before its readers matched would
  // be lost to them (volatile), so the plant starts when they are all there. Matching is seen from
  // the writer's side first, and a reader may match the writer on its own side much later (a
  // Cyclone recorder behind a Fast DDS plant can match 0.7 s after the other readers, and its
  // record would begin at state 13). Such a reader acknowledges nothing, and skips what was written
  // before it matched: state 0 is written until every reader has acknowledged it, and the flight,
  // which writes it again, begins once they all have.
  const auto run_readers = [&] {
    std::set<std::string> of_run;
    for (const auto& p : participant.discovered_participants(0ns))
      if (p.identity && p.identity->run_id == run_id) of_run.insert(p.guid_prefix);
    int n = 0;
    for (const auto& endpoint : participant.discovered_endpoints(0ns))
      n += !endpoint.is_writer && endpoint.topic == dds::topics::kPlantState &&
           of_run.count(endpoint.participant_guid_prefix);
    return n;
  };
  if (run_id != 0)
    for (const auto give_up = Clock::now() + start_timeout;
         run_readers() < readers_expected && Clock::now() < give_up && !stop_requested();)
      std::this_thread::sleep_for(20ms);
  if (!states.wait_for_readers(readers_expected, start_timeout))
    FG_LOG_WARN("only %d of %d readers of %s matched within %lld ms; starting anyway", states.status().matched_readers,
                readers_expected, dds::topics::kPlantState, static_cast<long long>(start_timeout.count()));
  const auto asked = Clock::now();
  if (acknowledged_within(states, kStartAcknowledged, kAskAgain, publish_state_0))
    FG_LOG_INFO(
        "every reader of %s acknowledged state 0 within %lld ms", dds::topics::kPlantState,
        static_cast<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - asked).count()));
  else if (!stop_requested())
    FG_LOG_WARN("not every reader of %s acknowledged state 0 within %lld s; starting anyway", dds::topics::kPlantState,
                static_cast<long long>(kStartAcknowledged.count()));
}

void wait_for_final_acknowledgments(dds::Writer<dds::PlantState>& states, std::chrono::seconds within) {
  // A recorder descheduled for 0.2 s behind a lockstep loop of 3000 steps/s would miss the last
  // states, were the plant to go before every reader has them.
  if (!acknowledged_within(states, within, 50ms, [] {}) && !stop_requested())
    FG_LOG_WARN("not every reader of %s acknowledged every state within %lld s", dds::topics::kPlantState,
                static_cast<long long>(within.count()));
}

}  // namespace fg::services
