#include "common/control/governor/navigation_field.h"

#include "common/geometry/support.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fg::control {
namespace {

// How far below `level` the segment must dip to count as blocked: kBlockTolerance [m] or
// kGrazeFraction of its length, whichever is larger. A way that only grazes the level (v on a face or
// a gently curved boundary, the goal r* on the same boundary a little further on) is not blocked.
constexpr double kBlockTolerance = 1e-4;
constexpr double kGrazeFraction = 0.05;
// The goal r* counts as on an obstacle's boundary within this much of the level [m].
constexpr double kOnBoundary = 1e-3;
constexpr int kSegmentSearchIterations = 40;  // golden-section steps: (0.618)^40 of the length

}  // namespace

NavigationField::NavigationField(const GovernorTuning& tuning)
    : eta_(tuning.nf_smoothing),
      zeta_(tuning.nf_influence),
      delta_(tuning.nf_static_margin),
      alpha_(tuning.nf_circulation),
      boundary_alpha_(tuning.nf_boundary_circulation),
      mode_(tuning.nf_mode) {}

void NavigationField::reset() {
  commitments_.clear();
  committed_goal_ = Eigen::Vector3d::Constant(1e300);
}

const int* NavigationField::commitment(const geometry::ObstacleMap& map, int obstacle) const {
  const Eigen::Vector3d key = geometry::support_point(map.spec(obstacle), Eigen::Vector3d::Zero());
  for (const auto& c : commitments_)
    if (c.key == key) return &c.side;
  return nullptr;
}

Eigen::Vector3d NavigationField::circulation_direction(const Eigen::Vector3d& n, const Eigen::Vector3d& net) {
  Eigen::Vector3d t = net - net.dot(n) * n;
  if (t.norm() > 1e-9) return t.normalized();
  t = Eigen::Vector3d::UnitZ().cross(n);
  if (t.norm() < 1e-9) t = Eigen::Vector3d::UnitX().cross(n);
  return t.normalized();
}

bool NavigationField::blocks(const geometry::ObstacleMap& map, int obstacle, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& r, double level) {
  const double length = (r - v).norm();
  const geometry::DistanceQuery at_v = map.distance(obstacle, v);
  if (at_v.distance < level - kBlockTolerance) return true;  // v itself is inside the level
  if (length < 1e-12) return false;
  const double below = level - std::max(kBlockTolerance, kGrazeFraction * length);
  const Eigen::Vector3d u = (r - v) / length;
  if (at_v.gradient.dot(u) >= 0.0) return false;  // convex and not decreasing at v: never lower on the segment
  auto clearance = [&](double t) { return map.distance(obstacle, v + t * u).distance; };
  // Golden-section search for the minimum of the convex clearance along [0, length].
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = length;
  double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
  double fa = clearance(a), fb = clearance(b);
  for (int i = 0; i < kSegmentSearchIterations; ++i) {
    if (std::min(fa, fb) < below) return true;
    if (fa < fb) {
      hi = b;
      b = a;
      fb = fa;
      a = hi - ratio * (hi - lo);
      fa = clearance(a);
    } else {
      lo = a;
      a = b;
      fa = fb;
      b = lo + ratio * (hi - lo);
      fb = clearance(b);
    }
  }
  return std::min({fa, fb, clearance(length)}) < below;
}

double NavigationField::weight(const geometry::DistanceQuery& q) const {
  return std::max((zeta_ - q.distance) / (zeta_ - delta_), 0.0);  // max((ζ − C_j)/(ζ − δ), 0) of (24b)
}

int NavigationField::cluster(const geometry::ObstacleMap& map, int obstacle) {
  if (cluster_version_ != map.version() || static_cast<int>(cluster_of_.size()) != map.size()) {
    cluster_version_ = map.version();
    cluster_of_.assign(static_cast<std::size_t>(map.size()), -1);
    members_.clear();
  }
  if (cluster_of_[static_cast<std::size_t>(obstacle)] >= 0) return cluster_of_[static_cast<std::size_t>(obstacle)];
  // Breadth first over the gaps the vehicle cannot pass.
  const double closed = 2.0 * (map.vehicle_radius() + delta_);
  const int id = static_cast<int>(members_.size());
  members_.push_back({obstacle});
  std::vector<int> frontier{obstacle};
  cluster_of_[static_cast<std::size_t>(obstacle)] = id;
  while (!frontier.empty()) {
    const int a = frontier.back();
    frontier.pop_back();
    const geometry::ObstacleSpec& spec = map.spec(a);
    // Candidates: obstacles within a's reach plus the closed gap of a's centre.
    map.within(geometry::support_point(spec, Eigen::Vector3d::Zero()),
               1.01 * geometry::bounding_radius(spec) + closed - map.vehicle_radius(), candidates_);
    for (const auto& q : candidates_) {
      int& mark = cluster_of_[static_cast<std::size_t>(q.obstacle)];
      if (mark >= 0 || geometry::gap_between(map, a, q.obstacle) >= closed) continue;
      mark = id;
      members_[static_cast<std::size_t>(id)].push_back(q.obstacle);
      frontier.push_back(q.obstacle);
    }
  }
  return id;
}

NavigationFieldParts NavigationField::evaluate(const Eigen::Vector3d& v, const Eigen::Vector3d& r,
                                               const Eigen::Vector3d& goal, const geometry::ObstacleMap& map) {
  NavigationFieldParts parts;
  const Eigen::Vector3d to_target = r - v;
  parts.attraction = to_target / std::max(to_target.norm(), eta_);  // (24a)
  map.within(v, zeta_, nearby_);                                    // nearest first
  if (mode_ == NavigationFieldMode::kCommittedSide) committed_terms(v, goal, map, parts);
  else if (!nearby_.empty()) paper_terms(parts);
  return parts;
}

void NavigationField::paper_terms(NavigationFieldParts& parts) const {
  if (mode_ == NavigationFieldMode::kWorstCase) {
    // (25): only the obstacle with the largest repulsion weight, i.e. the smallest clearance.
    const auto& worst = nearby_.front();
    parts.worst_obstacle = worst.obstacle;
    parts.repulsion = weight(worst) * worst.gradient;
    if (worst.distance < zeta_)  // H(ζ − C_j*) of (24c)
      parts.circulation = alpha_ * circulation_direction(worst.gradient, parts.attraction + parts.repulsion);
    return;
  }
  double largest = -1.0;
  for (const auto& q : nearby_) {
    parts.repulsion += weight(q) * q.gradient;  // −w (o_j − v)^ = w ∇C_j (24b)
    if (weight(q) > largest) {
      largest = weight(q);
      parts.worst_obstacle = q.obstacle;
    }
  }
  const Eigen::Vector3d net = parts.attraction + parts.repulsion;
  for (const auto& q : nearby_)
    if (q.distance < zeta_) parts.circulation += alpha_ * circulation_direction(q.gradient, net);  // (24c)
}

void NavigationField::committed_terms(const Eigen::Vector3d& v, const Eigen::Vector3d& goal,
                                      const geometry::ObstacleMap& map, NavigationFieldParts& parts) {
  if ((goal - committed_goal_).norm() > 0.0) {  // a new goal: new choices
    commitments_.clear();
    committed_goal_ = goal;
  }
  // Choices are released for the obstacles v has left (C_j > ζ).
  commitments_.erase(
      std::remove_if(commitments_.begin(), commitments_.end(),
                     [&](const Commitment& c) {
                       return std::none_of(nearby_.begin(), nearby_.end(), [&](const geometry::DistanceQuery& q) {
                         return geometry::support_point(map.spec(q.obstacle), Eigen::Vector3d::Zero()) == c.key;
                       });
                     }),
      commitments_.end());
  if (nearby_.empty()) return;
  const auto& worst = nearby_.front();
  parts.worst_obstacle = worst.obstacle;
  parts.repulsion = weight(worst) * worst.gradient;  // (25)
  blocking_.clear();
  std::vector<int> clusters;
  for (const auto& q : nearby_)
    if (q.distance < zeta_ && blocks(map, q.obstacle, v, goal, delta_)) clusters.push_back(cluster(map, q.obstacle));
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& q : nearby_)  // the blocking obstacles and their clusters' other members near v
    if (q.distance < zeta_ && std::find(clusters.begin(), clusters.end(), cluster(map, q.obstacle)) != clusters.end()) {
      blocking_.push_back(q);
      normal += std::max(weight(q), 1e-6) * q.gradient;
    }
  const double near_goal = std::min((goal - v).norm() / eta_, 1.0);  // as (24a): at rest at r*, not circling it
  if (blocking_.empty()) {
    // The way to r* is free, or only grazes a boundary. Where r* lies on the boundary v is on (an
    // inadmissible r: r* on the obstacle r is in), circulation leads along it toward r*, as the
    // paper's sign rule does; elsewhere attraction and repulsion alone.
    const bool goal_on_worst =
        worst.distance < zeta_ && map.distance(worst.obstacle, goal).distance < delta_ + kOnBoundary;
    if (goal_on_worst) {
      Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ().cross(worst.gradient);
      if (tangent.norm() > 1e-9) {
        tangent.normalize();
        const double toward = tangent.dot(goal - v);
        if (std::abs(toward) > 1e-12) {
          parts.side = toward > 0.0 ? 1 : -1;
          parts.circulation = alpha_ * near_goal * parts.side * tangent;
        }
      }
    }
    return;
  }
  // Repulsion from every blocking obstacle, not only the worst: in a notch between two of them the
  // worst one's alone pushes v into the other, and the way out is back along their boundaries.
  for (const auto& q : blocking_)
    if (q.obstacle != worst.obstacle) parts.repulsion += weight(q) * q.gradient;
  if (normal.norm() < 1e-9) normal = blocking_.front().gradient;
  normal.normalize();
  // The nearest blocking obstacle's sense; obstacles blocking for the first time take it too, or,
  // where none of them has one yet, the shorter way round all of them.
  int side = 0;
  for (const auto& q : blocking_)
    if (const int* committed = commitment(map, q.obstacle)) {
      side = *committed;
      break;
    }
  if (side == 0) side = shorter_side(v, goal, map, normal, clusters);
  for (const auto& q : blocking_)
    if (!commitment(map, q.obstacle))
      commitments_.push_back({geometry::support_point(map.spec(q.obstacle), Eigen::Vector3d::Zero()), side});
  parts.side = side;
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ().cross(normal);
  if (tangent.norm() < 1e-9) tangent = Eigen::Vector3d::UnitX().cross(normal);
  tangent = side * tangent.normalized();
  // Circulation in the committed sense, plus whatever of the attraction pulls against it: a
  // circulation weaker than the attraction's tangential part only moves the equilibrium on a face.
  const double against = std::min(parts.attraction.dot(tangent), 0.0);
  parts.circulation = (boundary_alpha_ * near_goal - against) * tangent;
}

// The sense (+1 counter-clockwise about +z, −1 clockwise) of the shorter way from v round the
// blocking clusters to r: via the extreme point of their silhouette (inflated by the vehicle's radius
// and δ_o) on either side of the line v → r, the one with the shorter path v → point → r.
int NavigationField::shorter_side(const Eigen::Vector3d& v, const Eigen::Vector3d& r, const geometry::ObstacleMap& map,
                                  const Eigen::Vector3d& normal, const std::vector<int>& clusters) {
  const Eigen::Vector3d along =
      (r - v).norm() > 1e-12 ? Eigen::Vector3d((r - v).normalized()) : Eigen::Vector3d(-normal);
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(along);  // left of the way v → r
  if (lateral.norm() < 1e-9) lateral = Eigen::Vector3d::UnitX().cross(along);
  lateral.normalize();
  const double inflation = map.vehicle_radius() + delta_;
  auto extreme = [&](const Eigen::Vector3d& direction) {
    Eigen::Vector3d best = v;
    double reach = -1e300;
    for (int id : clusters)
      for (int j : members_[static_cast<std::size_t>(id)]) {
        const Eigen::Vector3d point = geometry::support_point(map.spec(j), direction) + inflation * direction;
        if (direction.dot(point - v) > reach) {
          reach = direction.dot(point - v);
          best = point;
        }
      }
    return best;
  };
  const Eigen::Vector3d left = extreme(lateral), right = extreme(-lateral);
  const double via_left = (left - v).norm() + (r - left).norm();
  const double via_right = (right - v).norm() + (r - right).norm();
  const Eigen::Vector3d way = via_left <= via_right ? Eigen::Vector3d(left - v) : Eigen::Vector3d(right - v);
  const Eigen::Vector3d ccw = Eigen::Vector3d::UnitZ().cross(normal);
  const double turn = ccw.dot(way);
  if (std::abs(turn) > 1e-12) return turn > 0.0 ? 1 : -1;
  return via_left <= via_right ? -1 : 1;  // v on the line through the extreme point: left is clockwise
}

}  // namespace fg::control
