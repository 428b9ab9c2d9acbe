#pragma once
// The plant simulator's parts: the simulated vehicle (26) and its two loops, lockstep and real
// time. Both apply a command only from the governor's writer, saturated to the actuator limits,
// and with no command for the command timeout (the governor died) fly the failsafe
// (plant_inputs.h) until commands come again.
#include "common/dds/participant.h"
#include "services/common/control_stack.h"
#include "services/common/plant_inputs.h"
#include "services/common/writer_filter.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <string>

namespace fg::services {

// The true vehicle: the planar quadrotor (26) with its own parameters (a mass scaled against the
// model's), integrated by RK4 substeps, with optional noise on the velocities per step.
class SimulatedPlant {
 public:
  struct Options {
    double mass_scale = 1.0;     // the plant's mass against the model's
    double process_noise = 0.0;  // standard deviation added to the velocities per step [m/s, rad/s]
    unsigned seed = 1;
  };
  SimulatedPlant(const config::LoadedScenario& scenario, const Options& options);

  const model::PlanarQuadrotor& vehicle() const { return vehicle_; }
  const Model::State& x() const { return x_; }
  const Model::Input& hover() const { return hover_; }
  // One sample Ts under u; false when the state is no longer finite.
  bool step(const Model::Input& u);
  dds::PlantState state_message(const std::string& vehicle_id, int k) const;

 private:
  const config::LoadedScenario* scenario_;
  const Options options_;
  const model::PlanarQuadrotor vehicle_;
  const Model fine_;  // one RK4 substep of Ts / plant_substeps
  const Model::Input hover_;
  Model::State x_;
  Model::Input applied_;
  std::mt19937 noise_source_;
  std::normal_distribution<double> noise_;
};

// What the loops do with the plant: publish state k, and step under u (false: the state is no
// longer finite, and the loop ends in failure).
struct PlantSteps {
  std::function<void(int k)> publish;
  std::function<bool(const Model::Input& u)> integrate;
};

// What both loops apply a command through: the governor's writer only, saturated to the limits,
// its backup and v handed to the failsafe.
struct CommandGate {
  PlantFailsafe* failsafe;
  ActuatorLimits* limits;
  WriterFilter* writers;
};

// How often a plant waiting for the command of its state publishes that state again (a governor
// that joined late has not seen it).
constexpr std::chrono::milliseconds kAskAgain(250);

// The lockstep loop. Command k is applied, and state k + 1 published, on the DDS thread that
// delivers the command (ReaderOptions::on_data_available): no hand-over to a thread of the
// service's own, one wake-up fewer per cycle. The main thread (run) asks again for a command that
// does not come, writing state k again every kAskAgain, and applies the failsafe input when the
// command's time is up. It keeps those times from when each state was written, so a delivery does
// not wake it (only the end of the run does): it wakes at most every kAskAgain or command timeout,
// not once a step. Locks: a delivery may hold the reader's vendor lock, then takes mutex_; mutex_
// is never held while taking from the reader.
class LockstepLoop {
 public:
  using Clock = std::chrono::steady_clock;
  // `first_input`: the last one applied before any command. The gate's parts are used under the
  // loop's lock.
  LockstepLoop(PlantSteps steps, CommandGate gate, int last_step, std::chrono::milliseconds start_timeout,
               std::chrono::milliseconds command_timeout, const Model::Input& first_input)
      : steps_(std::move(steps)),
        gate_(gate),
        last_step_(last_step),
        start_timeout_(start_timeout),
        command_timeout_(command_timeout),
        held_(first_input) {}

  // From the reader's creation on (its on_data_available); takes nothing before attach().
  void on_commands();
  void attach(dds::Reader<dds::ControlCommand>& commands);
  // The main thread's part, once the readers of the state are there, until the last step or a stop.
  // False: the state is no longer finite.
  bool run();
  std::uint64_t failsafes() const;

 private:
  // Under mutex_.
  bool over() const { return failed_ || k_ == last_step_; }
  void advance(const Model::Input& u);
  void publish(int k);  // state k written; its command's time, and the next ask, count from now

  const PlantSteps steps_;
  const CommandGate gate_;
  const int last_step_;
  const std::chrono::milliseconds start_timeout_, command_timeout_;
  std::atomic<dds::Reader<dds::ControlCommand>*> commands_{nullptr};
  mutable std::mutex mutex_;  // the members below, between the deliveries and the main thread
  std::condition_variable changed_;
  int k_ = 0;                       // the step whose command is awaited
  Clock::time_point step_started_;  // when state k_ was first written
  Clock::time_point last_asked_;    // when it was last written
  bool failed_ = false;
  Model::Input held_;  // the last input applied
  std::uint64_t failsafes_ = 0;
};

// The real-time loop: a step every period of the wall clock under the zero-order hold of the latest
// command; a step whose command is late holds the last input (the failsafe's late()), and one with
// no command for the command timeout flies the failsafe. The flight begins when the loop is closed,
// as in lockstep: state 0 is published again every kAskAgain until its command comes, for at most
// the start timeout, and the clock starts then (a governor still waiting for its inputs would
// otherwise leave the first steps to the failsafe).
class RealtimeLoop {
 public:
  using Clock = std::chrono::steady_clock;
  RealtimeLoop(PlantSteps steps, CommandGate gate, dds::Reader<dds::ControlCommand>& commands, int last_step,
               Clock::duration period, std::chrono::milliseconds start_timeout,
               std::chrono::milliseconds command_timeout)
      : steps_(std::move(steps)),
        gate_(gate),
        commands_(&commands),
        last_step_(last_step),
        period_(period),
        start_timeout_(start_timeout),
        command_timeout_(command_timeout) {}

  // Until the last step or a stop; false: the state is no longer finite.
  bool run(const Model::Input& first_input);
  std::uint64_t failsafes() const { return failsafes_; }  // steps under the failsafe
  std::uint64_t late() const { return late_; }            // steps without a command in time, the last one held

 private:
  bool command_for(int k, Clock::time_point until, Model::Input* u);  // the command answering step k, by `until`
  bool first_command(Model::Input* u);

  const PlantSteps steps_;
  const CommandGate gate_;
  dds::Reader<dds::ControlCommand>* commands_;
  const int last_step_;
  const Clock::duration period_;
  const std::chrono::milliseconds start_timeout_, command_timeout_;
  std::uint64_t failsafes_ = 0, late_ = 0;
};

// Before the flight: waits until `readers_expected` readers of fg/plant/state matched (with a run
// id, readers of this run's participants; an inspector such as `fgctl topic echo` also matches),
// then writes state 0 (`publish_state_0`) until every reader has acknowledged it, each wait at most
// `start_timeout`; a shortfall is logged, and the flight starts anyway.
void wait_for_state_readers(dds::Participant& participant, std::uint64_t run_id, dds::Writer<dds::PlantState>& states,
                            int readers_expected, std::chrono::milliseconds start_timeout,
                            const std::function<void()>& publish_state_0);

// After the last state: until every reader has acknowledged every state (what a slower reader has
// not acknowledged goes with the writer's history), at most `within` or a stop; a shortfall is logged.
void wait_for_final_acknowledgments(dds::Writer<dds::PlantState>& states, std::chrono::seconds within);

}  // namespace fg::services
