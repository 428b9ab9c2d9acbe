#include "services/fgctl/in_process_run.h"

#include "common/geometry/sensed_world.h"
#include "common/record/run_outputs.h"
#include "services/common/controllers.h"

#include <memory>
#include <stdexcept>
#include <vector>

namespace fg::fgctl {

namespace {

// The in-process NMPC client, its replies shown to an observer on their way back.
class ObservedNmpcClient final : public control::nmpc::NmpcClient<services::Model> {
 public:
  ObservedNmpcClient(control::nmpc::NmpcClient<services::Model>& inner, const SolveObserver& observer)
      : inner_(&inner), observer_(&observer) {}
  control::nmpc::NmpcReply<services::Model> solve(const control::nmpc::NmpcRequest<services::Model>& request) override {
    auto reply = inner_->solve(request);
    if (*observer_) (*observer_)(request, reply);
    return reply;
  }

 private:
  control::nmpc::NmpcClient<services::Model>* inner_;
  const SolveObserver* observer_;
};

}  // namespace

InProcessRun run_in_process(const config::LoadedScenario& scenario, const std::string& controller, int horizon,
                            const std::function<void(int k, int steps)>& progress, const SolveObserver& on_solve) {
  using services::Model;
  const auto kind = services::controller_kind(controller);
  if (!kind)
    throw std::invalid_argument("unknown controller '" + controller + "' (known: " + services::known_controllers() +
                                ")");
  if (services::uses_nmpc(*kind) && horizon < 1) throw std::invalid_argument("NMPC horizon must be >= 1");
  const int run_horizon = services::uses_nmpc(*kind) ? horizon : 0;

  const services::ControlStack stack(scenario, run_horizon);
  const geometry::ObstacleMap truth = scenario.make_map();
  // What the controllers know: the truth, or with a sensing radius what the vehicle has come near.
  geometry::SensedWorld sensed(truth, scenario.sensing_radius);
  sensed.sense(stack.plant.position(scenario.initial_state));
  geometry::ObstacleMap known = sensed.known_map();
  control::nmpc::InProcessNmpcClient<Model> solver(stack.ocp, stack.sqp, known);
  ObservedNmpcClient client(solver, on_solve);
  const std::unique_ptr<control::Controller<Model>> law =
      services::make_controller(*kind, stack, known, scenario.governor, client, run_horizon);

  std::vector<control::TimedTarget> targets;
  for (const auto& t : scenario.targets) targets.push_back({t.time, stack.plant.reference_position(t.r)});
  control::SimulationOptions options;
  options.sample_time = scenario.governor.sample_time;
  options.duration = scenario.duration;
  options.plant_substeps = scenario.plant_substeps;
  options.progress = progress;
  // As fg_perception publishes it: a new map version whenever SensedWorld says so, with the region
  // it knows all of.
  if (scenario.sensing_radius > 0.0) {
    law->set_known_region(sensed.sensed_at(), sensed.radius());
    options.sense = [&](const Eigen::Vector3d& position) {
      if (!sensed.sense(position)) return;
      known = sensed.known_map();
      law->set_known_region(sensed.sensed_at(), sensed.radius());
    };
  }
  InProcessRun run;
  run.result = control::simulate<Model>(stack.plant, *law, truth, scenario.initial_state, targets, options);
  run.summary =
      record::summarize<Model>(scenario, run.result, stack.model, truth, controller, run_horizon, "in-process");
  return run;
}

}  // namespace fg::fgctl
