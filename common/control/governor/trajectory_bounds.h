#pragma once
// How far a planned trajectory stays inside the state bounds of X between its nodes (beyond the
// paper: the NMPC's (7d) holds at the nodes only, with its margin, while the plant flies the whole
// of every interval of the segment it follows, the first one always and all of them under POSS).
// Each interval [ξ_i, ξ_i+1] with μ_i held is bounded by the Hermite cubic of inter_sample.h.
#include "common/control/governor/inter_sample.h"
#include "common/control/terminal_law.h"

#include <algorithm>
#include <limits>

namespace fg::control {

// min over the intervals from `first` on and the bounded states of the distance of the interval's
// range to the bound: negative when a peak between two nodes leaves X. +inf when there is no
// interval or the model has no state bounds.
template <class Model>
double inter_sample_state_margin(const Model& model, const Trajectory<Model>& trajectory, int first = 0) {
  const auto& plant = model.continuous();
  const auto& bounds = plant.state_bounds();
  double margin = std::numeric_limits<double>::infinity();
  for (int i = std::max(first, 0); i < trajectory.horizon() && !bounds.empty(); ++i) {
    const auto& x = trajectory.states[static_cast<std::size_t>(i)];
    const auto& x_next = trajectory.states[static_cast<std::size_t>(i) + 1];
    const auto& u = trajectory.inputs[static_cast<std::size_t>(i)];
    const auto rate = plant.derivative(x, u), rate_next = plant.derivative(x_next, u);
    for (const auto& b : bounds) {
      const InterSampleRange range =
          hermite_range(x(b.index), rate(b.index), x_next(b.index), rate_next(b.index), model.sample_time());
      margin = std::min({margin, range.lower - b.lower, b.upper - range.upper});
    }
  }
  return margin;
}

}  // namespace fg::control
