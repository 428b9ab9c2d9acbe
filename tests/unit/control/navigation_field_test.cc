#include "common/control/governor/navigation_field.h"
#include "common/control/governor/admissibility.h"
#include "common/control/governor/feasible_step.h"
#include "common/control/governor/reference_update.h"
#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>

namespace fg::control {
namespace {
using namespace testing;

const double kR = 0.375;

TEST(NavigationField, AttractionAloneAwayFromObstacles) {
  GovernorTuning t;
  t.nf_mode = NavigationFieldMode::kWorstCase;  // the paper's (25)
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::circle({10.0, 10.0}, 0.5));
  NavigationField nf(t);
  const auto far = nf.evaluate({0, 0, 0}, {3, 4, 0}, map);
  EXPECT_LT((far.total() - Eigen::Vector3d(0.6, 0.8, 0)).norm(), 1e-12);  // (24a): unit, towards r
  EXPECT_EQ(far.worst_obstacle, -1);
  const auto near = nf.evaluate({0, 0, 0}, {0.005, 0, 0}, map);
  EXPECT_NEAR(near.total().norm(), 0.5, 1e-12);  // within η: ‖r − v‖ / η
}

TEST(NavigationField, RepulsionBalancesAttractionAtTheStaticMargin) {
  GovernorTuning t;
  t.nf_mode = NavigationFieldMode::kWorstCase;  // the paper's (25)
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::circle({0.0, 0.0}, 1.0));
  NavigationField nf(t);
  // v at clearance δ on the left of the obstacle, r straight behind it (a saddle of (24a)+(24b)).
  const Eigen::Vector3d v(-(1.0 + kR + t.nf_static_margin), 0.0, 0.0);
  const auto p = nf.evaluate(v, {5, 0, 0}, map);
  EXPECT_EQ(p.worst_obstacle, 0);
  EXPECT_NEAR((p.attraction + p.repulsion).norm(), 0.0, 1e-9);            // weight (ζ − δ)/(ζ − δ) = 1
  EXPECT_NEAR(p.circulation.norm(), t.nf_circulation, 1e-12);             // circulation still moves v around
  EXPECT_NEAR(p.circulation.dot(Eigen::Vector3d(-1, 0, 0)), 0.0, 1e-12);  // tangential
}

TEST(NavigationField, CirculationFollowsTheNetFieldsSide) {
  GovernorTuning t;
  t.nf_mode = NavigationFieldMode::kWorstCase;  // the paper's (25)
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::circle({0.0, 0.0}, 1.0));
  NavigationField nf(t);
  const Eigen::Vector3d v(-1.6, 0.0, 0.0);
  for (double ry : {-3.0, -0.5, 0.5, 3.0}) {
    const auto p = nf.evaluate(v, {5, ry, 0}, map);
    const Eigen::Vector3d net = p.attraction + p.repulsion;
    EXPECT_GT(p.circulation.dot(net), 0.0) << "r_y " << ry;  // the sign rule of α in the text
    EXPECT_EQ(p.circulation.y() > 0.0, ry > 0.0);
    EXPECT_GT(p.repulsion.dot(Eigen::Vector3d(-1, 0, 0)), 0.0);  // pushes away from the obstacle
  }
  const auto outside = nf.evaluate({-3.0, 0.0, 0.0}, {5, 1, 0}, map);  // C > ζ
  EXPECT_EQ(outside.repulsion.norm(), 0.0);
  EXPECT_EQ(outside.circulation.norm(), 0.0);
}

TEST(NavigationField, WorstCaseUsesOnlyTheNearestObstacleAndSumUsesAll) {
  GovernorTuning t;
  t.nf_mode = NavigationFieldMode::kWorstCase;  // the paper's (25)
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::circle({0.0, 2.0}, 1.0));
  map.add(geometry::ObstacleSpec::circle({2.2, 0.0}, 1.0));
  const Eigen::Vector3d v(0.0, 0.5, 0.0);  // clearance 0.125 to the first, 0.825 to the second
  NavigationField worst(t);
  const auto pw = worst.evaluate(v, {-5, 0, 0}, map);
  EXPECT_EQ(pw.worst_obstacle, 0);
  EXPECT_LT(std::abs(pw.repulsion.x()), 1e-12);  // only the first obstacle's (vertical) gradient
  EXPECT_LT(pw.repulsion.y(), 0.0);
  t.nf_mode = NavigationFieldMode::kSummed;
  t.nf_influence = 1.0;
  NavigationField summed(t);
  const auto ps = summed.evaluate(v, {-5, 0, 0}, map);
  EXPECT_LT(ps.repulsion.x(), 0.0);  // the second obstacle pushes too
}

TEST(StaticAdmissibility, ObstacleMarginAndClosestPoint) {
  TestWorld w;
  w.map.add(geometry::ObstacleSpec::circle({1.0, 1.0}, 0.5));
  const StaticAdmissibility<Model> admissible(w.model, w.map, w.tuning);
  EXPECT_TRUE(admissible.contains(Reference(0.0, 0.0)));
  EXPECT_FALSE(admissible.contains(Reference(0.9, 1.1)));
  EXPECT_FALSE(admissible.contains(Reference(1.0 - 0.5 - kR - 0.06, 1.0)));  // inside δ_o
  EXPECT_TRUE(admissible.contains(Reference(1.0 - 0.5 - kR - 0.08, 1.0)));
  EXPECT_FALSE(admissible.contains(Reference(std::nan(""), 0.0)));
  // r* of Fig. 3: on the bisector of the second quadrant around [1, 1], at clearance δ_o.
  const Reference r_star = admissible.closest_admissible(Reference(0.9, 1.1));
  const double reach = (0.5 + kR + w.tuning.nf_static_margin) / std::sqrt(2.0);
  EXPECT_NEAR(r_star(0), 1.0 - reach, 1e-9);
  EXPECT_NEAR(r_star(1), 1.0 + reach, 1e-9);
  EXPECT_EQ(admissible.closest_admissible(Reference(4.0, 4.0)), Reference(4.0, 4.0));
}

TEST(ReferenceUpdate, NeverOvershootsAndShrinksKappaWhenInadmissible) {
  GovernorTuning t;
  const KappaSchedule schedule(t);
  const Eigen::Vector3d v0(0, 0, 0), r(1, 0, 0), rho(1, 0, 0);
  auto always = [](const Eigen::Vector3d&) { return true; };
  const auto big = guess_reference(v0, r, 500.0, rho, 1.0, t, schedule, always);
  EXPECT_TRUE(big.admissible);
  EXPECT_NEAR((big.v - r).norm(), 0.0, 1e-12);  // capped at ‖r − v‖ (line 14)
  const auto small = guess_reference(v0, r, 2.0, rho, 1.0, t, schedule, always);
  EXPECT_NEAR(small.v.x(), 2.0 * t.sample_time, 1e-12);  // κ Ts Δ⁺ ‖ρ‖
  const auto still = guess_reference(v0, r, 0.0, rho, 1.0, t, schedule, always);
  EXPECT_EQ(still.v, v0);  // Δ⁺ = 0 keeps v
  auto left_half = [](const Eigen::Vector3d& v) { return v.x() < 0.3; };
  const auto shrunk = guess_reference(v0, r, 8.0, rho, 1.0, t, schedule, left_half);
  EXPECT_TRUE(shrunk.admissible);  // steps 0.4, 0.32, 0.256 m for κ = 1, 0.8, 0.64
  EXPECT_NEAR(shrunk.v.x(), 0.256, 1e-12);
  EXPECT_NEAR(shrunk.kappa, 0.8 * 0.8, 1e-12);
  EXPECT_EQ(shrunk.iterations, 3);
  auto never = [](const Eigen::Vector3d&) { return false; };
  const auto none = guess_reference(v0, r, 20.0, rho, 1.0, t, schedule, never);
  EXPECT_FALSE(none.admissible);
  EXPECT_EQ(none.iterations, t.static_iterations);
  EXPECT_EQ(schedule.shrink(t.kappa_min), t.kappa_min);  // κ stays in [κ̲, κ̄]
  EXPECT_EQ(schedule.grow(1.0), 1.0);
}

// The committed-side field on a flat face: r straight behind a box, v in front of it. The paper's
// sign rule follows the attraction's tangential part, which flips at the foot of the perpendicular
// (a stable point of v); the committed side does not, and the tangential field keeps at least α.
TEST(CommittedSideField, KeepsItsSideAcrossTheFootOfAFlatFace) {
  GovernorTuning t;
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::rectangle({3.0, 0.0}, {0.6, 3.0}, 0.0));
  const double x = 3.0 - 0.3 - kR - t.nf_static_margin - 0.01;  // just outside V_δ's boundary
  const Eigen::Vector3d r(6.0, 0.0, 0.0);
  EXPECT_TRUE(NavigationField::blocks(map, 0, {x, 0.2, 0.0}, r, t.nf_static_margin));
  EXPECT_FALSE(NavigationField::blocks(map, 0, {x, 0.2, 0.0}, {x, 3.0, 0.0}, t.nf_static_margin));
  NavigationField committed(t);
  const auto first = committed.evaluate({x, 0.2, 0.0}, r, map);
  ASSERT_NE(first.side, 0);
  const Eigen::Vector3d along(0.0, first.total().y() > 0.0 ? 1.0 : -1.0, 0.0);
  for (double y : {0.2, 0.05, 0.0, -0.05, -0.2, -1.0}) {  // across the foot at y = 0 and beyond
    const auto p = committed.evaluate({x, y, 0.0}, r, map);
    EXPECT_EQ(p.side, first.side) << "y " << y;
    EXPECT_GE(p.total().dot(along), t.nf_circulation - 1e-9) << "y " << y;
  }
  t.nf_mode = NavigationFieldMode::kWorstCase;
  NavigationField paper(t);
  const double above = paper.evaluate({x, 0.2, 0.0}, r, map).total().y();
  const double below = paper.evaluate({x, -0.2, 0.0}, r, map).total().y();
  EXPECT_LT(above, 0.0);  // the paper's field points at the foot from both sides: v stops there
  EXPECT_GT(below, 0.0);
  committed.reset();
  const Eigen::Vector3d nothing_blocks(x, 0.2, 0.0);
  EXPECT_EQ(committed.evaluate(nothing_blocks, {x, 3.0, 0.0}, map).circulation.norm(), 0.0);
}

TEST(FeasibleStepProjection, SlidesAlongEveryBoundaryAndLeadsBackIn) {
  GovernorTuning t;
  geometry::ObstacleMap map(kR);
  map.add(geometry::ObstacleSpec::circle({3.0, 0.7}, 0.6));
  map.add(geometry::ObstacleSpec::circle({3.0, -0.7}, 0.6));
  const double level = 0.6 + kR + t.nf_static_margin;
  const Eigen::Vector3d notch(3.0 - std::sqrt(level * level - 0.7 * 0.7), 0.0, 0.0);  // on both levels
  const FeasibleStepProjection projection(t.nf_static_margin);
  auto clearance_after = [&](const Eigen::Vector3d& v, const Eigen::Vector3d& d) { return map.min_distance(v + d); };
  const auto into = projection.project(notch, {0.1, 0.0, 0.0}, map);  // straight into the corner
  EXPECT_TRUE(into.feasible);
  EXPECT_LT(into.step.norm(), 1e-6);
  const auto slanted = projection.project(notch, {0.05, 0.1, 0.0}, map);  // into the upper obstacle
  EXPECT_TRUE(slanted.feasible);
  EXPECT_GE(clearance_after(notch, slanted.step), t.nf_static_margin);
  const auto back = projection.project(notch, {-0.1, 0.02, 0.0}, map);  // out: unchanged
  EXPECT_EQ(back.step, Eigen::Vector3d(-0.1, 0.02, 0.0));
  const Eigen::Vector3d inside(notch.x() - 0.03, 0.4, 0.0);  // inside the upper obstacle's margin
  const double clearance = map.min_distance(inside);
  ASSERT_LT(clearance, t.nf_static_margin);
  const auto out = projection.project(inside, Eigen::Vector3d::Zero(), map);
  EXPECT_TRUE(out.feasible);
  EXPECT_GE(clearance_after(inside, out.step), t.nf_static_margin);
  EXPECT_LT(out.step.norm(), t.nf_static_margin - clearance + 1e-6);  // straight out along the gradient
}

TEST(StaticAdmissibility, TiedClosestPointsTheOneNearestToTheReferenceFirst) {
  TestWorld w;
  w.map.add(geometry::ObstacleSpec::rectangle({3.0, 0.0}, {0.8, 2.0}, 0.0));
  const StaticAdmissibility<Model> admissible(w.model, w.map, w.tuning);
  const double reach = 0.4 + kR + w.tuning.nf_static_margin;
  const auto from_left = admissible.closest_admissible_set(Reference(3.0, 0.0), Reference(0.0, 0.0));
  ASSERT_EQ(from_left.size(), 2u);  // the middles of the two long faces
  EXPECT_NEAR(from_left[0](0), 3.0 - reach, 1e-9);
  EXPECT_NEAR(from_left[1](0), 3.0 + reach, 1e-9);
  const auto from_right = admissible.closest_admissible_set(Reference(3.0, 0.0), Reference(6.0, 0.5));
  EXPECT_NEAR(from_right[0](0), 3.0 + reach, 1e-9);
  const auto off_centre = admissible.closest_admissible_set(Reference(3.1, 0.0), Reference(0.0, 0.0));
  ASSERT_EQ(off_centre.size(), 1u);
  EXPECT_LT((off_centre[0] - admissible.closest_admissible(Reference(3.1, 0.0))).norm(), 1e-9);
  w.map.clear();
  w.map.add(geometry::ObstacleSpec::circle({0.0, 0.0}, 1.0));  // a circle's centre: the point toward v
  const auto ring = admissible.closest_admissible_set(Reference(0.0, 0.0), Reference(0.0, -5.0));
  EXPECT_GT(ring.size(), 2u);
  EXPECT_NEAR(ring[0](0), 0.0, 1e-9);
  EXPECT_NEAR(ring[0](1), -(1.0 + kR + w.tuning.nf_static_margin), 1e-9);
  EXPECT_EQ(admissible.closest_admissible_set(Reference(4.0, 4.0), Reference(0.0, 0.0)).front(), Reference(4.0, 4.0));
}

}  // namespace
}  // namespace fg::control
