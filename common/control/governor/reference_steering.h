#pragma once
// Lines 11-18 of Algorithm 1 as one piece, shared by FG-NMPC and ERG+PSC: the navigation field at
// v(k−1) toward the target, and the guess of v(k) with κ shrinking until it is in V_δ.
//
// With the paper's fields ((24), (25)) this is the paper's: the field's target is r and line 14's step
// is used as printed. With the committed-side field (navigation_field.h), beyond the paper and for
// arrival only:
// - the field's goal, which decides whether an obstacle blocks the way and which way round it is
//   shorter, is r* (admissibility.h's set, the tie broken toward v(k−1)), recomputed when r or the
//   map changes, so that for an inadmissible r v settles where the vehicle must end rather than
//   circling the obstacle r lies in (the attraction (24a) is still toward r, which holds v on V_δ's
//   boundary at r*, as in the paper);
// - line 14's step is projected onto V_δ's feasible directions (feasible_step.h), which also leads a
//   v(k−1) left outside V_δ by a map update back in.
// Either way every guess is only a candidate: line 15 tests it against V_δ, and the caller applies
// it only through lines 19 and 23.
#include "common/control/governor/admissibility.h"
#include "common/control/governor/feasible_step.h"
#include "common/control/governor/navigation_field.h"
#include "common/control/governor/reference_update.h"
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <cstdint>
#include <limits>

namespace fg::control {

template <class Model>
class ReferenceSteering {
 public:
  using Reference = typename Model::Reference;

  ReferenceSteering(const Model& model, const geometry::ObstacleMap& map, const GovernorTuning& tuning)
      : model_(&model),
        map_(&map),
        tuning_(tuning),
        schedule_(tuning),
        admissible_(model, map, tuning),
        field_(tuning),
        projection_(tuning.nf_static_margin) {}

  void reset() {
    field_.reset();
    target_version_ = std::numeric_limits<std::uint64_t>::max();
  }

  // Lines 11-18 from v(k−1) toward r(k), with Δ⁺ and the guess κ(k) of line 12.
  ReferenceGuess guess(const Eigen::Vector3d& v_previous, const Eigen::Vector3d& r, double dsm_plus, double kappa) {
    const Eigen::Vector3d rho = field_.evaluate(v_previous, r, goal(v_previous, r), *map_).total();     // line 11
    auto in_v_delta = [&](const Eigen::Vector3d& v) { return admissible_.contains(to_reference(v)); };  // line 15
    if (!committed()) return guess_reference(v_previous, r, dsm_plus, rho, kappa, tuning_, schedule_, in_v_delta);
    return guess_reference(v_previous, r, dsm_plus, rho, kappa, tuning_, schedule_, in_v_delta,
                           [&](const Eigen::Vector3d& v, const Eigen::Vector3d& step) {
                             return projection_.project(v, step, *map_).step;
                           });
  }

 private:
  // The field's goal: r, or (committed-side mode) r*, recomputed when r or the map changes.
  const Eigen::Vector3d& goal(const Eigen::Vector3d& v_previous, const Eigen::Vector3d& r) {
    if (!committed()) return r;
    if (target_version_ != map_->version() || (r - target_r_).norm() > 0.0) {
      target_r_ = r;
      target_version_ = map_->version();
      const auto& plant = model_->continuous();
      target_ = plant.reference_position(
          admissible_
              .closest_admissible_set(plant.reference_from_position(r), plant.reference_from_position(v_previous))
              .front());
    }
    return target_;
  }

  bool committed() const { return tuning_.nf_mode == NavigationFieldMode::kCommittedSide; }
  Reference to_reference(const Eigen::Vector3d& p) const { return model_->continuous().reference_from_position(p); }

  const Model* model_;
  const geometry::ObstacleMap* map_;
  GovernorTuning tuning_;
  KappaSchedule schedule_;
  StaticAdmissibility<Model> admissible_;
  NavigationField field_;
  FeasibleStepProjection projection_;
  Eigen::Vector3d target_r_ = Eigen::Vector3d::Zero(), target_ = Eigen::Vector3d::Zero();  // r, and its goal
  std::uint64_t target_version_ = std::numeric_limits<std::uint64_t>::max();
};

}  // namespace fg::control
