#pragma once
// The ERG+PSC baseline of Table I (first column): the governor moves v with the DSM of the PSC
// prediction from the current state (Algorithm 1 with the PSC in place of the NMPC, N = 0), with the
// same κ adaptation; the saturated PSC (29) is the controller.
#include "common/control/controller.h"
#include "common/control/governor/dynamic_safety_margin.h"
#include "common/control/governor/reference_steering.h"
#include "common/control/terminal_law.h"

#include <chrono>

namespace fg::control {

template <class Model>
class ErgPsc final : public Controller<Model> {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;

  ErgPsc(const TerminalLaw<Model>& law, const geometry::ObstacleMap& map, const GovernorTuning& tuning)
      : law_(&law), schedule_(tuning), dsm_(law, map, tuning), steering_(law.model(), map, tuning) {}

  void reset(const State& x0) override {
    const auto& plant = law_->model().continuous();
    v_ = plant.reference_position(plant.reference_of_state(x0));  // line 2: v(−1) = m_x⁻¹(x(0))
    kappa_ = schedule_.initial;                                   // line 8
    first_ = true;
    steering_.reset();
  }

  void set_known_region(const Eigen::Vector3d& centre, double radius) override {
    dsm_.set_known_region(centre, radius);
  }

  Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    record.k = k;
    record.r = r;
    record.source = CommandSource::kPsc;
    if (first_) {
      first_ = false;
      record.decision = Decision::kInit;
      record.source = CommandSource::kInit;
      record.reason = "v(0) = m_x^-1(x(0))";
    } else {
      record.dsm = dsm_.evaluate(x, to_reference(v_));  // line 10 (from x(k))
      const double dsm_plus = std::max(record.dsm.value, 0.0);
      const ReferenceGuess guess = steering_.guess(v_, r, dsm_plus, kappa_);  // lines 11-18
      record.static_iterations = guess.iterations;
      if (!guess.admissible) {  // lines 36-40: κ was already reduced in the loop
        kappa_ = guess.kappa;
        record.decision = Decision::kStaticInadmissible;
        record.reason = "no v in V_delta after l_bar tries";
      } else if ((guess.v - v_).norm() == 0.0) {
        kappa_ = guess.kappa;
        record.decision = Decision::kHeld;
        record.reason = dsm_plus == 0.0 ? "DSM <= 0" : "v = r";
      } else {
        record.dsm_candidate = dsm_.evaluate(x, to_reference(guess.v));  // line 23 with N = 0
        record.candidate_evaluated = true;
        if (record.dsm_candidate.value >= 0.0) {
          v_ = guess.v;                          // line 24
          kappa_ = schedule_.grow(guess.kappa);  // line 29
          record.decision = Decision::kApplied;
        } else {
          kappa_ = schedule_.shrink(guess.kappa);  // line 35
          record.decision = Decision::kDynamicCheckFailed;
          record.reason = "candidate DSM < 0";
        }
      }
    }
    const auto governed = Clock::now();
    const Input u = (*law_)(x, to_reference(v_));  // (29), saturated
    record.v = v_;
    record.kappa = kappa_;
    record.governor_seconds = std::chrono::duration<double>(governed - start).count();
    record.controller_seconds = std::chrono::duration<double>(Clock::now() - governed).count();
    return u;
  }

 private:
  Reference to_reference(const Eigen::Vector3d& p) const {
    return law_->model().continuous().reference_from_position(p);
  }

  const TerminalLaw<Model>* law_;
  KappaSchedule schedule_;
  DynamicSafetyMargin<Model> dsm_;
  ReferenceSteering<Model> steering_;
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double kappa_ = 1.0;
  bool first_ = true;
};

}  // namespace fg::control
