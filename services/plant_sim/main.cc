// fg_plant_sim: the plant (26) integrated with RK4 substeps; publishes fg/plant/state, applies
// fg/control/command. Lockstep: state k, then the command answering k, then the step, on the DDS
// thread that delivers the command. Real time: a step every Ts of the wall clock under the
// zero-order hold of the latest command. In both, with no command for --command-timeout-ms (the
// governor died), the failsafe (plant_inputs.h): the governor's last backup, then the PSC (29)
// toward its last v, until commands come again. Every command is saturated to the actuator limits.
#include "common/control/terminal_law.h"
#include "services/common/runtime.h"
#include "services/plant_sim/plant_loops.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <string>

namespace fg::services {
namespace {

using namespace std::chrono_literals;

// After the last state, at most, before the participant is deleted: until every reader has
// acknowledged every state (or SIGTERM, as fgctl sends once it has recorded the whole run).
constexpr std::chrono::seconds kFinalAckWait(5);

enum class Mode { kLockstep, kRealtime };

struct PlantOptions {
  Mode mode = Mode::kLockstep;
  int steps = 0;
  std::chrono::milliseconds command_timeout{2000};  // lockstep; real time: 200 ms
  std::chrono::milliseconds start_timeout{60000};
  Failsafe failsafe = Failsafe::kBackup;
  SimulatedPlant::Options plant;
};

int plant_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"mode", "MODE", "lockstep | realtime", "lockstep"});
  options.push_back({"steps", "K", "last step k (default: the scenario's duration / Ts)", ""});
  options.push_back({"command-timeout-ms", "MS",
                     "no command for this long: the failsafe (default 2000 lockstep, 200 real time)", ""});
  options.push_back({"start-timeout-ms", "MS", "wait this long for the first command (both modes)", "60000"});
  options.push_back({"failsafe", "NAME",
                     "backup (the governor's last backup, then the PSC (29) toward its v) | hover (the PSC hover where "
                     "the failsafe began) | hold (the last command)",
                     "backup"});
  options.push_back({"process-noise", "STD", "noise on the velocities per step (default off)", "0"});
  options.push_back({"mass-scale", "S", "plant mass / model mass (default 1: no mismatch)", "1"});
  options.push_back({"seed", "N", "noise seed", "1"});
  options.push_back({"wait-for-readers", "N",
                     "start once N readers of fg/plant/state matched (or the start timeout); with --run-id, N readers "
                     "of this run's participants",
                     "1"});
  cli::Args args("fg_plant_sim",
                 "The plant simulator: integrates the planar quadrotor (26) with RK4 substeps, publishes\n"
                 "fg/plant/state and applies fg/control/command (lockstep or real time).",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  PlantOptions o;
  const std::string mode = args.get("mode");
  if (mode == "lockstep") o.mode = Mode::kLockstep;
  else if (mode == "realtime") o.mode = Mode::kRealtime;
  else throw cli::UsageError("--mode: unknown '" + mode + "' (known: lockstep, realtime)");
  const std::string failsafe_name = args.get("failsafe");
  if (failsafe_name == "backup") o.failsafe = Failsafe::kBackup;
  else if (failsafe_name == "hover") o.failsafe = Failsafe::kHover;
  else if (failsafe_name == "hold") o.failsafe = Failsafe::kHold;
  else throw cli::UsageError("--failsafe: unknown '" + failsafe_name + "' (known: backup, hover, hold)");
  o.command_timeout = std::chrono::milliseconds(args.has("command-timeout-ms") ? args.get_int("command-timeout-ms")
                                                : o.mode == Mode::kLockstep    ? 2000
                                                                               : 200);
  o.start_timeout = std::chrono::milliseconds(args.get_int("start-timeout-ms"));
  if (o.command_timeout <= 0ms || o.start_timeout <= 0ms) throw cli::UsageError("timeouts must be > 0");
  o.plant.process_noise = args.get_double("process-noise");
  o.plant.mass_scale = args.get_double("mass-scale");
  if (!(o.plant.process_noise >= 0.0) || !(o.plant.mass_scale > 0.0))
    throw cli::UsageError("--process-noise >= 0, --mass-scale > 0");
  o.plant.seed = static_cast<unsigned>(args.get_int("seed"));
  const int readers_expected = args.get_int("wait-for-readers");
  if (readers_expected < 0) throw cli::UsageError("--wait-for-readers: must be >= 0");
  ServiceContext c = make_context(args, "plant_sim");
  const auto& s = c.scenario;
  const double ts = s.governor.sample_time;
  o.steps = args.has("steps") ? args.get_int("steps") : static_cast<int>(std::floor(s.duration / ts + 1e-9));

  SimulatedPlant plant(s, o.plant);
  // The failsafe's PSC: the controller's nominal model and gain K (not the true plant's).
  const model::PlanarQuadrotor nominal_vehicle(s.vehicle);
  const Model nominal(nominal_vehicle, ts, s.model_substeps);
  const control::TerminalLaw<Model> psc(nominal, s.cost, nominal_vehicle.reference_of_state(s.initial_state));
  PlantFailsafe failsafe(o.failsafe, plant.vehicle(), psc, plant.x());
  ActuatorLimits limits(plant.vehicle());
  auto& p = *c.participant;
  WriterFilter writers(dds::topics::kControlCommand, "governor", WriterFilter::Unnamed::kTake,
                       writer_service(p, c.run_id));
  const CommandGate gate{&failsafe, &limits, &writers};
  auto states = p.writer<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState, writer_options());
  const PlantSteps steps{[&](int k) { states->write(plant.state_message(c.vehicle_id, k)); },
                         [&](const Model::Input& u) { return plant.step(u); }};
  std::optional<LockstepLoop> lockstep;
  if (o.mode == Mode::kLockstep)
    lockstep.emplace(steps, gate, o.steps, o.start_timeout, o.command_timeout, plant.hover());
  // Lockstep: taken and applied on the delivering thread (after lockstep, so destroyed before it).
  // Unwatched: the plant's own command timeout, not the DDS deadline, starts the failsafe.
  auto commands = p.reader<dds::ControlCommand>(
      dds::topics::kControlCommand, dds::QosProfile::kCommand, unwatched_reader_options(),
      lockstep ? dds::ReaderOptions(c.vehicle_id, [&lockstep] { lockstep->on_commands(); })
               : dds::ReaderOptions(c.vehicle_id));

  wait_for_state_readers(p, c.run_id, *states, readers_expected, o.start_timeout, [&] { steps.publish(0); });
  // A command 0 that answered those states is dropped: the flight writes state 0 again, the governor
  // answers it again, and the flight starts with that answer, not with the wait for the readers.
  dds::ControlCommand before_the_flight;
  while (commands->take(before_the_flight)) {
  }
  FG_LOG_INFO("%s, %d steps of %.3f s, %d substeps", mode.c_str(), o.steps, ts, s.plant_substeps);
  std::uint64_t failsafes = 0, late = 0;
  if (lockstep) {
    lockstep->attach(*commands);
    if (!lockstep->run()) return cli::kFailure;
    failsafes = lockstep->failsafes();
  } else {
    RealtimeLoop realtime(
        steps, gate, *commands, o.steps,
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(ts)),
        o.start_timeout, o.command_timeout);
    if (!realtime.run(plant.hover())) return cli::kFailure;
    failsafes = realtime.failsafes();
    late = realtime.late();
  }
  wait_for_final_acknowledgments(*states, kFinalAckWait);
  FG_LOG_INFO(
      "stopped at t = %.2f s; %llu steps without a command in time (%llu under the failsafe); %llu commands "
      "rejected at the boundary, %llu refused (not the governor's), %llu outside the actuator limits (saturated), "
      "%llu backups unusable",
      o.steps * ts, static_cast<unsigned long long>(late + failsafes), static_cast<unsigned long long>(failsafes),
      static_cast<unsigned long long>(commands->status().rejected), static_cast<unsigned long long>(writers.refused()),
      static_cast<unsigned long long>(limits.outside()), static_cast<unsigned long long>(failsafe.unusable_backups()));
  log_other_runs({{dds::topics::kControlCommand, commands->status()}});
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) {
  return fg::services::run_service("fg_plant_sim", argc, argv, fg::services::plant_main);
}
