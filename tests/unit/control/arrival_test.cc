// Arrival with the committed-side navigation field and the projected step (beyond the paper), for
// ERG+PSC and FG-NMPC (N = 5) in closed loop: round each primitive with the target straight behind
// it, out of a corner between two obstacles, back into V_δ after a map update. Every step is
// audited independently of the controller: a v(k) that moved is in V_δ (line 19) and its candidate
// passes line 23 (recomputed here from the NMPC's answer, or from x(k) for ERG+PSC).
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "common/control/simulation.h"
#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>

namespace fg::control {
namespace {
using namespace testing;
using geometry::ObstacleSpec;

// The in-process NMPC, keeping its last answer for the audit.
class RecordingClient final : public nmpc::NmpcClient<Model> {
 public:
  RecordingClient(const nmpc::Ocp<Model>& ocp, const geometry::ObstacleMap& map)
      : solver_(ocp, nmpc::SqpSettings{}, map) {}
  nmpc::NmpcReply<Model> solve(const nmpc::NmpcRequest<Model>& request) override {
    last_request = request;
    last_reply = solver_.solve(request);
    return last_reply;
  }
  nmpc::NmpcRequest<Model> last_request;
  nmpc::NmpcReply<Model> last_reply;

 private:
  nmpc::InProcessNmpcClient<Model> solver_;
};

struct Flight {
  bool reached = false;
  int steps_to_reach = -1;
  long violations = 0;
  int audited = 0;  // steps whose v moved, each checked against lines 19 and 23
  Eigen::Vector3d final_v = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> v;  // v(k) of every step
  std::vector<Decision> decisions;
};

enum class Law { kErgPsc, kFgNmpc };
std::string law_name(Law law) { return law == Law::kErgPsc ? "erg-psc" : "fg-nmpc"; }

class Arrival : public ::testing::TestWithParam<Law> {
 protected:
  // Flies from hover at `start` toward `target` for at most `steps`; `before_step(k, map)` may change
  // the map the controller sees (the truth for the safety check is `truth`, or the same map).
  Flight fly(const Eigen::Vector2d& start, const Eigen::Vector2d& target, int steps,
             const std::function<void(int, geometry::ObstacleMap&)>& before_step = {},
             const geometry::ObstacleMap* truth = nullptr) {
    State x0 = State::Zero();
    x0.head<2>() = start;
    const Reference r0(start.x(), start.y());
    const TerminalLaw<Model> law(w_.model, w_.cost, r0);
    nmpc::OcpSettings ocp_settings;
    ocp_settings.horizon = 5;
    const nmpc::Ocp<Model> ocp(law, w_.cost, ocp_settings);
    RecordingClient client(ocp, w_.map);
    std::unique_ptr<Controller<Model>> controller;
    w_.tuning.nf_mode = mode_;
    if (GetParam() == Law::kErgPsc) controller = std::make_unique<ErgPsc<Model>>(law, w_.map, w_.tuning);
    else controller = std::make_unique<FgNmpc<Model>>(law, w_.map, w_.tuning, client, 5);
    const StaticAdmissibility<Model> v_delta(w_.model, w_.map, w_.tuning);
    const DynamicSafetyMargin<Model> dsm(law, w_.map, w_.tuning);
    const Model fine(w_.plant, w_.tuning.sample_time / 20, 1);
    SafetyChecker<Model> checker(w_.plant, truth ? *truth : w_.map);
    controller->reset(x0);
    const Eigen::Vector3d r(target.x(), target.y(), 0.0);
    State x = x0;
    Eigen::Vector3d v_before(start.x(), start.y(), 0.0);
    Flight flight;
    for (int k = 0; k < steps; ++k) {
      if (before_step) before_step(k, w_.map);
      StepRecord record;
      const Input u = controller->step(k, x, r, record);
      if ((record.v - v_before).norm() > 0.0) {  // v moved: lines 19 and 23 must have held
        ++flight.audited;
        const Reference v(record.v.x(), record.v.y());
        EXPECT_EQ(record.decision, Decision::kApplied) << "k " << k;
        EXPECT_TRUE(v_delta.contains(v)) << "k " << k << ": v(k) outside V_delta";
        if (GetParam() == Law::kErgPsc) {
          EXPECT_GE(dsm.evaluate(x, v).value, 0.0) << "k " << k;  // line 23 with N = 0
        } else {
          EXPECT_TRUE(client.last_reply.solved) << "k " << k;
          EXPECT_EQ(client.last_request.v, v) << "k " << k;
          const Trajectory<Model> candidate = poss(client.last_reply.solution, law, v);  // lines 21-22
          EXPECT_GE(dsm.evaluate(candidate.states.back(), v).value, 0.0) << "k " << k;   // line 23
        }
      }
      v_before = record.v;
      flight.v.push_back(record.v);
      flight.decisions.push_back(record.decision);
      x = integrate_sample(fine, 20, x, u, &checker);
      if (!flight.reached && (x.head<2>() - target).norm() <= 0.05) {
        flight.reached = true;
        flight.steps_to_reach = k;
      }
    }
    flight.violations = checker.tally().violations;
    flight.final_v = v_before;
    return flight;
  }

  TestWorld w_;
  NavigationFieldMode mode_ = NavigationFieldMode::kCommittedSide;
};

// One primitive between the start and a target straight behind it, 3 m tall across the way: a
// flat face (box, polygon), a long ellipse and, for reference, a circle.
TEST_P(Arrival, GetsRoundEachPrimitiveWithTheTargetStraightBehindIt) {
  const std::vector<std::pair<std::string, ObstacleSpec>> primitives{
      {"circle", ObstacleSpec::circle({3.0, 0.0}, 1.2)},
      {"ellipse", ObstacleSpec::ellipse({3.0, 0.0}, {0.3, 1.5}, 0.0)},
      {"box", ObstacleSpec::rectangle({3.0, 0.0}, {0.6, 3.0}, 0.0)},
      {"rotated box", ObstacleSpec::rectangle({3.0, 0.0}, {0.6, 3.0}, 0.3)},
      {"polygon", ObstacleSpec::convex_polygon({{2.7, -1.5}, {3.3, -1.5}, {3.3, 1.5}, {2.7, 1.5}})},
  };
  for (const auto& [name, spec] : primitives) {
    w_.map.clear();
    w_.map.add(spec);
    const Flight f = fly({0.0, 0.0}, {6.0, 0.0}, 400);
    EXPECT_TRUE(f.reached) << law_name(GetParam()) << ", " << name << ": v ended at " << f.final_v.transpose();
    EXPECT_EQ(f.violations, 0) << name;
    EXPECT_GT(f.audited, 50) << name;
  }
}

// Two circles whose inflated sets overlap (closer than the vehicle's width: Assumption 6 broken).
// The vehicle hovers in the notch between them, its v on both boundaries; a target behind it, then
// one beyond the pair, are reached.
TEST_P(Arrival, SlidesOutOfACornerBetweenTwoOverlappingObstacles) {
  w_.map.add(ObstacleSpec::circle({3.0, 0.7}, 0.6));
  w_.map.add(ObstacleSpec::circle({3.0, -0.7}, 0.6));
  const double level = 0.6 + w_.plant.collision_radius() + w_.tuning.nf_static_margin + 1e-3;
  const Eigen::Vector2d notch(3.0 - std::sqrt(level * level - 0.7 * 0.7), 0.0);
  ASSERT_GE(w_.map.min_distance({notch.x(), notch.y(), 0.0}), w_.tuning.nf_static_margin);
  const Flight back = fly(notch, {0.5, 0.3}, 200);
  EXPECT_TRUE(back.reached) << law_name(GetParam()) << ": v ended at " << back.final_v.transpose();
  EXPECT_EQ(back.violations, 0);
  const Flight beyond = fly(notch, {6.0, 0.0}, 500);
  EXPECT_TRUE(beyond.reached) << law_name(GetParam()) << ": v ended at " << beyond.final_v.transpose();
  EXPECT_EQ(beyond.violations, 0);
}

// A map update puts an obstacle 0.03 m from where v rests, hovering at its target (inside V_δ's
// margin δ_o = 0.07 m; the vehicle itself clear of it): v is back in V_δ within a few steps and stays
// there. With the paper's field v is frozen outside V_δ for good: every guess of lines 12-18 is v(k−1)
// itself (Δ⁺ = 0) and inadmissible.
TEST_P(Arrival, ComesBackIntoVDeltaAfterAMapUpdate) {
  constexpr int kUpdate = 20, kBound = 10, kSteps = 120;
  const ObstacleSpec late = ObstacleSpec::circle({0.0, 1.0 + 0.375 + 0.03}, 1.0);
  geometry::ObstacleMap truth(w_.plant.collision_radius());
  truth.add(late);
  const StaticAdmissibility<Model> in_truth(w_.model, truth, w_.tuning);
  auto update = [&](int k, geometry::ObstacleMap& map) {
    if (k == kUpdate) map.add(late);
  };
  auto first_back = [&](const Flight& f) {
    for (int k = kUpdate; k < static_cast<int>(f.v.size()); ++k)
      if (in_truth.contains(Reference(f.v[k].x(), f.v[k].y()))) return k;
    return -1;
  };
  ASSERT_FALSE(in_truth.contains(Reference(0.0, 0.0)));
  const Flight f = fly({0.0, 0.0}, {0.0, 0.0}, kSteps, update, &truth);
  const int back = first_back(f);
  ASSERT_GE(back, kUpdate) << law_name(GetParam()) << ": v never back in V_delta, ended at " << f.final_v.transpose();
  EXPECT_LE(back, kUpdate + kBound);
  for (int k = back; k < kSteps; ++k) EXPECT_TRUE(in_truth.contains(Reference(f.v[k].x(), f.v[k].y()))) << "k " << k;
  EXPECT_EQ(f.violations, 0);
  const Flight away = fly({0.0, 0.0}, {0.0, -2.0}, 200, update, &truth);  // and a target elsewhere is reached
  EXPECT_TRUE(away.reached) << law_name(GetParam()) << ": v ended at " << away.final_v.transpose();

  mode_ = NavigationFieldMode::kWorstCase;
  const Flight paper = fly({0.0, 0.0}, {0.0, 0.0}, kSteps, update, &truth);
  EXPECT_EQ(first_back(paper), -1);
  EXPECT_EQ(paper.decisions.back(), Decision::kStaticInadmissible);
  EXPECT_EQ(paper.violations, 0);
}

std::string test_name(const ::testing::TestParamInfo<Law>& param) {
  return param.param == Law::kErgPsc ? "ErgPsc" : "FgNmpc";
}
INSTANTIATE_TEST_SUITE_P(Laws, Arrival, ::testing::Values(Law::kErgPsc, Law::kFgNmpc), test_name);

}  // namespace
}  // namespace fg::control
