// The governor's hot pieces: one DSM (21) with N_FG = 100 prediction steps, and one NF (23)-(25)
// evaluation, on the Fig. 3 world (15 circles) and on random worlds of 100 and 1,000 obstacles.
#include "common/config/scenario.h"
#include "common/control/governor/dynamic_safety_margin.h"
#include "common/control/governor/navigation_field.h"
#include "common/control/terminal_law.h"
#include "common/model/planar_quadrotor.h"

#include <benchmark/benchmark.h>

#include <random>

namespace {

using Model = fg::model::DiscreteModel<fg::model::PlanarQuadrotor>;

struct World {
  fg::config::LoadedScenario scenario =
      fg::config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  fg::model::PlanarQuadrotor plant{scenario.vehicle};
  Model model{plant, scenario.governor.sample_time, 1};
  fg::control::TerminalLaw<Model> law{model, scenario.cost, Model::Reference::Zero()};
  fg::geometry::ObstacleMap map{plant.collision_radius()};

  explicit World(int obstacles) {
    if (obstacles <= 15) {
      map = scenario.make_map();
      return;
    }
    std::mt19937 rng(1);  // circles of radius 0.05-0.2 m spread over a square growing with their number
    const double side = 9.0 * std::sqrt(obstacles / 15.0);
    std::uniform_real_distribution<double> pos(-side / 2, side / 2), radius(0.05, 0.2);
    while (map.size() < obstacles) {
      const Eigen::Vector2d c(pos(rng), pos(rng));
      if (c.norm() > 1.5) map.add(fg::geometry::ObstacleSpec::circle(c, radius(rng)));
    }
  }
};

// A prediction from a moving state at the origin towards v = [1.5, -0.3] (the start of Fig. 3), clear
// of every obstacle (a penetrating prediction takes FCL's slower signed-distance path).
void BM_Dsm(benchmark::State& state) {
  const World w(static_cast<int>(state.range(0)));
  const fg::control::DynamicSafetyMargin<Model> dsm(w.law, w.map, w.scenario.governor);
  Model::State x = Model::State::Zero();
  x(3) = 0.8;
  const Model::Reference v(1.5, -0.3);
  for (auto _ : state) benchmark::DoNotOptimize(dsm.evaluate(x, v).value);
  state.SetLabel(std::to_string(w.map.size()) +
                 " obstacles, N_FG = " + std::to_string(w.scenario.governor.prediction_steps));
}
BENCHMARK(BM_Dsm)->Arg(15)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_NavigationField(benchmark::State& state) {
  const World w(static_cast<int>(state.range(0)));
  fg::control::NavigationField nf(w.scenario.governor);
  const Eigen::Vector3d v(2.0, -0.4, 0.0), r(9.0, 0.0, 0.0);  // within ζ of the obstacle at [3, 0.1]
  for (auto _ : state) benchmark::DoNotOptimize(nf.evaluate(v, r, w.map).total());
}
BENCHMARK(BM_NavigationField)->Arg(15)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
