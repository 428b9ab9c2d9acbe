#pragma once
// Where one state goes between two samples (beyond the paper, whose constraints (21d) hold at the
// samples only). With the input held over [t_i, t_i + h] (zero-order hold), a state's path is
// approximated by the cubic Hermite interpolant of its values p0, p1 and time derivatives d0, d1 at
// both ends; its range over the interval is that of the cubic, found in closed form. The error is
// O(h^4 max|p''''|) (h = Ts = 0.05 s: at most 2.9e-4 m/s for the planar quadrotor's ẏ over its
// flight envelope, |φ| <= 0.8, |φ̇| <= 5 rad/s, full torque; trajectory_bounds_test), where a check at
// the samples alone misses peaks of O(h^2 max|p'''|) (1.7e-2 m/s was seen in a fault trial).
#include <algorithm>
#include <cmath>

namespace fg::control {

struct InterSampleRange {
  double lower = 0.0;
  double upper = 0.0;
};

// The range over [0, h] of the cubic p with p(0) = p0, p'(0) = d0, p(h) = p1, p'(h) = d1.
inline InterSampleRange hermite_range(double p0, double d0, double p1, double d1, double h) {
  InterSampleRange range{std::min(p0, p1), std::max(p0, p1)};
  // p(s h) = h00(s) p0 + h10(s) h d0 + h01(s) p1 + h11(s) h d1, s ∈ [0, 1]; dp/ds = a s² + b s + c.
  const double m0 = h * d0, m1 = h * d1;
  const double a = 6.0 * (p0 - p1) + 3.0 * (m0 + m1);
  const double b = 6.0 * (p1 - p0) - 4.0 * m0 - 2.0 * m1;
  const double c = m0;
  auto include = [&](double s) {
    if (!(s > 0.0 && s < 1.0)) return;
    const double s2 = s * s, s3 = s2 * s;
    const double p =
        (2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * m0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * m1;
    range.lower = std::min(range.lower, p);
    range.upper = std::max(range.upper, p);
  };
  const double scale = std::abs(a) + std::abs(b) + std::abs(c);
  if (std::abs(a) <= 1e-12 * scale) {  // dp/ds linear (or constant)
    if (b != 0.0) include(-c / b);
    return range;
  }
  const double discriminant = b * b - 4.0 * a * c;
  if (discriminant < 0.0) return range;  // monotone on [0, 1]
  // The two roots without cancellation: q = −(b + sign(b) √disc) / 2, s = q / a and c / q.
  const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
  include(q / a);
  if (q != 0.0) include(c / q);
  return range;
}

}  // namespace fg::control
