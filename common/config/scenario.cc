#include "common/config/scenario.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

namespace fg::config {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::TextFormat;

// One step of a field path: the field and, for repeated fields, the element (-1 otherwise).
struct PathStep {
  const FieldDescriptor* field;
  int index;
};
using FieldPath = std::vector<PathStep>;

class CollectFirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    if (message_.empty()) {
      line_ = line;
      column_ = column;
      message_ = message;
    }
  }
  bool failed() const { return !message_.empty(); }
  int line_ = 0;
  int column_ = 0;
  std::string message_;
};

// Reports semantic errors at the place of the offending field in the text.
class Checker {
 public:
  Checker(std::string source, const TextFormat::ParseInfoTree& tree) : source_(std::move(source)), tree_(tree) {}

  [[noreturn]] void fail(const FieldPath& path, const std::string& message) const {
    std::ostringstream out;
    out << source_;
    const auto where = locate(path);
    if (where.first >= 0) out << ':' << where.first + 1 << ':' << where.second + 1;
    out << ": " << describe(path) << ": " << message;
    throw ScenarioError(out.str());
  }

  void require(bool ok, const FieldPath& path, const std::string& message) const {
    if (!ok) fail(path, message);
  }

  // Every double in the message (recursively) must be finite.
  void require_finite(const Message& message, FieldPath path) const {
    const Descriptor* d = message.GetDescriptor();
    const Reflection* r = message.GetReflection();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->is_repeated()) {
        for (int j = 0; j < r->FieldSize(message, f); ++j) {
          path.push_back({f, j});
          if (f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE)
            require(std::isfinite(r->GetRepeatedDouble(message, f, j)), path, "must be a finite number");
          else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE)
            require_finite(r->GetRepeatedMessage(message, f, j), path);
          path.pop_back();
        }
      } else if (r->HasField(message, f)) {
        path.push_back({f, -1});
        if (f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE)
          require(std::isfinite(r->GetDouble(message, f)), path, "must be a finite number");
        else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) require_finite(r->GetMessage(message, f), path);
        path.pop_back();
      }
    }
  }

 private:
  std::pair<int, int> locate(const FieldPath& path) const {
    const TextFormat::ParseInfoTree* tree = &tree_;
    std::pair<int, int> best{-1, -1};
    for (const auto& step : path) {
      // A repeated field is located by its first element when no element is named.
      const int index = step.field->is_repeated() ? std::max(step.index, 0) : -1;
      const auto loc = tree->GetLocation(step.field, index);
      if (loc.line >= 0) best = {loc.line, loc.column};
      if (step.field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) break;
      tree = tree->GetTreeForNested(step.field, index);
      if (!tree) break;
    }
    return best;
  }
  static std::string describe(const FieldPath& path) {
    std::string s;
    for (const auto& step : path) {
      if (!s.empty()) s += '.';
      s += step.field->name();
      if (step.index >= 0) s += '[' + std::to_string(step.index) + ']';
    }
    return s.empty() ? "scenario" : s;
  }

  std::string source_;
  const TextFormat::ParseInfoTree& tree_;
};

const FieldDescriptor* field_of(const Message& m, const char* name) {
  const FieldDescriptor* f = m.GetDescriptor()->FindFieldByName(name);
  if (!f) throw std::logic_error(std::string("scenario schema has no field ") + name);
  return f;
}

FieldPath operator+(FieldPath path, PathStep step) {
  path.push_back(step);
  return path;
}

Eigen::Vector2d point2(const google::protobuf::RepeatedField<double>& values, const Checker& check,
                       const FieldPath& path) {
  check.require(values.size() == 2, path, "expected 2 numbers [y, z], got " + std::to_string(values.size()));
  return {values.Get(0), values.Get(1)};
}

geometry::ObstacleSpec obstacle_spec(const Obstacle& o, const Checker& check, const FieldPath& path) {
  switch (o.shape_case()) {
    case Obstacle::kCircle: {
      const FieldPath p = path + PathStep{field_of(o, "circle"), -1};
      const auto center = point2(o.circle().center(), check, p + PathStep{field_of(o.circle(), "center"), -1});
      check.require(o.circle().has_radius(), p, "radius is missing");
      check.require(o.circle().radius() > 0.0, p + PathStep{field_of(o.circle(), "radius"), -1}, "must be > 0");
      return geometry::ObstacleSpec::circle(center, o.circle().radius());
    }
    case Obstacle::kEllipse: {
      const FieldPath p = path + PathStep{field_of(o, "ellipse"), -1};
      const auto center = point2(o.ellipse().center(), check, p + PathStep{field_of(o.ellipse(), "center"), -1});
      const FieldPath axes_path = p + PathStep{field_of(o.ellipse(), "semi_axes"), -1};
      const auto axes = point2(o.ellipse().semi_axes(), check, axes_path);
      check.require(axes.minCoeff() > 0.0, axes_path, "semi-axes must be > 0");
      return geometry::ObstacleSpec::ellipse(center, axes, o.ellipse().angle());
    }
    case Obstacle::kBox: {
      const FieldPath p = path + PathStep{field_of(o, "box"), -1};
      const auto center = point2(o.box().center(), check, p + PathStep{field_of(o.box(), "center"), -1});
      const FieldPath size_path = p + PathStep{field_of(o.box(), "size"), -1};
      const auto size = point2(o.box().size(), check, size_path);
      check.require(size.minCoeff() > 0.0, size_path, "sizes must be > 0");
      return geometry::ObstacleSpec::rectangle(center, size, o.box().angle());
    }
    case Obstacle::kPolygon: {
      const FieldPath p = path + PathStep{field_of(o, "polygon"), -1};
      std::vector<Eigen::Vector2d> vertices;
      for (int i = 0; i < o.polygon().vertices_size(); ++i)
        vertices.push_back(
            point2(o.polygon().vertices(i).p(), check, p + PathStep{field_of(o.polygon(), "vertices"), i}));
      auto spec = geometry::ObstacleSpec::convex_polygon(vertices);
      try {
        geometry::validate(spec);
      } catch (const std::invalid_argument& e) {
        check.fail(p, e.what());
      }
      return spec;
    }
    case Obstacle::SHAPE_NOT_SET:
      break;
  }
  check.fail(path, "obstacle has no shape (circle, ellipse, box or polygon)");
}

std::vector<double> weights(const google::protobuf::RepeatedField<double>& values, std::vector<double> defaults,
                            const Checker& check, const FieldPath& path) {
  if (values.empty()) return defaults;
  check.require(values.size() == static_cast<int>(defaults.size()), path,
                "expected " + std::to_string(defaults.size()) + " weights, got " + std::to_string(values.size()));
  std::vector<double> w(values.begin(), values.end());
  for (double x : w) check.require(x >= 0.0, path, "weights must be >= 0");
  return w;
}

// The file's stem with every character is_safe_name does not allow replaced by '_'.
std::string safe_stem(const std::string& source_name) {
  std::string stem = std::filesystem::path(source_name).stem().string();
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '.' && c != '-') c = '_';
  while (!stem.empty() && stem.front() == '.') stem.erase(stem.begin());
  if (stem.size() > kMaxNameLength) stem.resize(kMaxNameLength);
  return stem.empty() ? "scenario" : stem;
}

}  // namespace

bool is_safe_name(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameLength || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

geometry::ObstacleMap LoadedScenario::make_map() const {
  geometry::ObstacleMap map(vehicle.collision_radius);
  map.add_all(obstacles);
  return map;
}

LoadedScenario parse_scenario(const std::string& text, const std::string& source_name) {
  LoadedScenario out;
  out.path = source_name;
  TextFormat::Parser parser;
  CollectFirstError errors;
  TextFormat::ParseInfoTree tree;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  Scenario& s = out.proto;
  if (!parser.ParseFromString(text, &s)) {
    std::ostringstream msg;
    msg << source_name << ':' << errors.line_ + 1 << ':' << errors.column_ + 1 << ": "
        << (errors.failed() ? errors.message_ : "could not parse");
    throw ScenarioError(msg.str());
  }
  const Checker check(source_name, tree);
  check.require_finite(s, {});

  auto at = [&](const Message& m, const char* name, const FieldPath& base = {}) {
    return base + PathStep{field_of(m, name), -1};
  };
  if (s.has_name()) {
    check.require(is_safe_name(s.name()), at(s, "name"),
                  "'" + s.name() + "' cannot name an output folder: use 1.." + std::to_string(kMaxNameLength) +
                      " of A-Z a-z 0-9 _ . - , not starting with '.'");
    out.name = s.name();
  } else {
    out.name = safe_stem(source_name);
  }

  // Vehicle.
  const Vehicle& v = s.vehicle();
  const FieldPath vehicle_path = at(s, "vehicle");
  check.require(v.model() == "planar_quadrotor", at(v, "model", vehicle_path),
                "unknown model '" + v.model() + "' (known: planar_quadrotor)");
  out.vehicle.mass = v.mass();
  out.vehicle.inertia = v.inertia();
  out.vehicle.gravity = v.gravity();
  out.vehicle.thrust_min = v.thrust_min();
  out.vehicle.thrust_max = v.thrust_max();
  out.vehicle.torque_min = v.torque_min();
  out.vehicle.torque_max = v.torque_max();
  out.vehicle.lateral_speed_max = v.lateral_speed_max();
  out.vehicle.collision_radius = s.world().vehicle_radius();
  check.require(s.world().vehicle_radius() > 0.0, at(s.world(), "vehicle_radius", at(s, "world")), "must be > 0");
  try {
    model::validate(out.vehicle);
  } catch (const std::invalid_argument& e) {
    check.fail(vehicle_path, e.what());
  }
  if (v.initial_state_size() > 0) {
    check.require(v.initial_state_size() == 6, at(v, "initial_state", vehicle_path),
                  "expected 6 numbers [y, z, phi, ydot, zdot, phidot]");
    for (int i = 0; i < 6; ++i) out.initial_state(i) = v.initial_state(i);
  }

  // World.
  const World& w = s.world();
  const FieldPath world_path = at(s, "world");
  check.require(w.sensing_radius() >= 0.0, at(w, "sensing_radius", world_path), "must be >= 0 (0 = unlimited)");
  out.sensing_radius = w.sensing_radius();
  const FieldDescriptor* obstacles_field = field_of(w, "obstacles");
  check.require(w.obstacles_size() <= kMaxObstacles, at(w, "obstacles", world_path),
                std::to_string(w.obstacles_size()) + " obstacles, over the cap of " + std::to_string(kMaxObstacles));
  for (int i = 0; i < w.obstacles_size(); ++i) {
    out.obstacles.push_back(obstacle_spec(w.obstacles(i), check, world_path + PathStep{obstacles_field, i}));
    out.obstacle_names.push_back(w.obstacles(i).has_name() ? w.obstacles(i).name() : "obstacle " + std::to_string(i));
  }
  geometry::ObstacleMap map(out.vehicle.collision_radius);
  map.add_all(out.obstacles);
  const Eigen::Vector3d start(out.initial_state(0), out.initial_state(1), 0.0);
  for (int i = 0; i < w.obstacles_size(); ++i) {
    const FieldPath path = world_path + PathStep{obstacles_field, i};
    const double clearance = map.distance(i, start).distance;
    if (clearance <= 0.0) {
      std::ostringstream msg;
      msg << "overlaps the vehicle at its initial position [" << start(0) << ", " << start(1) << "] (clearance "
          << clearance << " m)";
      check.fail(path, msg.str());
    }
  }

  // Tuning.
  const Tuning& t = s.tuning();
  const FieldPath tp = at(s, "tuning");
  auto positive = [&](double value, const char* name) { check.require(value > 0.0, at(t, name, tp), "must be > 0"); };
  auto at_least = [&](long value, long least, const char* name) {
    check.require(value >= least, at(t, name, tp), "must be >= " + std::to_string(least));
  };
  positive(t.sample_time(), "sample_time");
  positive(t.slack_weight(), "slack_weight");
  positive(t.terminal_input_weight_scale(), "terminal_input_weight_scale");
  check.require(t.obstacle_margin() >= 0.0, at(t, "obstacle_margin", tp), "must be >= 0");
  check.require(t.state_bound_margin() >= 0.0, at(t, "state_bound_margin", tp), "must be >= 0");
  at_least(t.sqp_max_iterations(), 1, "sqp_max_iterations");
  at_least(t.qp_max_iterations(), 1, "qp_max_iterations");
  at_least(t.horizon(), 1, "horizon");
  check.require(t.horizon() <= kMaxHorizon, at(t, "horizon", tp), "must be <= " + std::to_string(kMaxHorizon));
  at_least(t.governor_prediction_steps(), 2, "governor_prediction_steps");
  positive(t.input_margin_scale(), "input_margin_scale");
  positive(t.state_margin_scale(), "state_margin_scale");
  positive(t.obstacle_margin_scale(), "obstacle_margin_scale");
  positive(t.terminal_energy_scale(), "terminal_energy_scale");
  check.require(t.kappa_rate() > 0.0 && t.kappa_rate() < 1.0, at(t, "kappa_rate", tp), "lambda must be in (0, 1)");
  check.require(t.kappa_min() > 0.0 && t.kappa_min() <= t.kappa_initial() && t.kappa_initial() <= t.kappa_max(),
                at(t, "kappa_min", tp), "need 0 < kappa_min <= kappa_initial <= kappa_max");
  at_least(t.static_iterations(), 1, "static_iterations");
  positive(t.nf_smoothing(), "nf_smoothing");
  check.require(t.nf_static_margin() > 0.0 && t.nf_static_margin() < t.nf_influence(), at(t, "nf_static_margin", tp),
                "need 0 < nf_static_margin < nf_influence");
  check.require(t.nf_circulation() >= 0.0, at(t, "nf_circulation", tp),
                "must be >= 0 (its sign is chosen per obstacle)");
  check.require(t.nf_boundary_circulation() >= 0.0, at(t, "nf_boundary_circulation", tp), "must be >= 0");
  check.require(t.static_box_margin_fraction() >= 0.0 && t.static_box_margin_fraction() < 1.0,
                at(t, "static_box_margin_fraction", tp), "must be in [0, 1)");
  at_least(t.model_substeps(), 1, "model_substeps");
  at_least(t.plant_substeps(), 1, "plant_substeps");

  out.cost.state_weights = weights(t.state_weights(), out.cost.state_weights, check, at(t, "state_weights", tp));
  out.cost.input_weights = weights(t.input_weights(), out.cost.input_weights, check, at(t, "input_weights", tp));
  for (double r : out.cost.input_weights)
    check.require(r > 0.0, at(t, "input_weights", tp), "R must be positive definite");
  out.cost.slack_weight = t.slack_weight();
  out.cost.terminal_input_weight_scale = t.terminal_input_weight_scale();

  control::GovernorTuning& g = out.governor;
  g.sample_time = t.sample_time();
  g.prediction_steps = t.governor_prediction_steps();
  g.input_margin_scale = t.input_margin_scale();
  g.state_margin_scale = t.state_margin_scale();
  g.obstacle_margin_scale = t.obstacle_margin_scale();
  g.terminal_energy_scale = t.terminal_energy_scale();
  g.obstacle_margin = t.obstacle_margin();
  g.state_bound_margin = t.state_bound_margin();
  g.kappa_initial = t.kappa_initial();
  g.kappa_rate = t.kappa_rate();
  g.kappa_min = t.kappa_min();
  g.kappa_max = t.kappa_max();
  g.static_iterations = t.static_iterations();
  g.nf_smoothing = t.nf_smoothing();
  g.nf_influence = t.nf_influence();
  g.nf_static_margin = t.nf_static_margin();
  g.nf_circulation = t.nf_circulation();
  g.nf_boundary_circulation = t.nf_boundary_circulation();
  switch (t.nf_mode()) {
    case WORST_CASE_OBSTACLE:
      g.nf_mode = control::NavigationFieldMode::kWorstCase;
      break;
    case SUM_OVER_OBSTACLES:
      g.nf_mode = control::NavigationFieldMode::kSummed;
      break;
    case COMMITTED_SIDE:
      g.nf_mode = control::NavigationFieldMode::kCommittedSide;
      break;
  }
  g.static_box_margin_fraction = t.static_box_margin_fraction();
  out.nmpc.horizon = t.horizon();
  out.nmpc.sqp_max_iterations = t.sqp_max_iterations();
  out.nmpc.qp_max_iterations = t.qp_max_iterations();
  out.nmpc.exact_hessian = t.sqp_exact_hessian();
  out.model_substeps = t.model_substeps();
  out.plant_substeps = t.plant_substeps();

  // Mission.
  const Mission& m = s.mission();
  const FieldPath mp = at(s, "mission");
  const FieldDescriptor* targets_field = field_of(m, "targets");
  check.require(m.targets_size() > 0, mp, "needs at least one target");
  double last_time = 0.0;
  for (int i = 0; i < m.targets_size(); ++i) {
    const FieldPath path = mp + PathStep{targets_field, i};
    const Target& target = m.targets(i);
    check.require(target.has_time(), path, "time is missing");
    check.require(target.time() >= last_time, at(target, "time", path), "targets must be in time order and times >= 0");
    last_time = target.time();
    out.targets.push_back({target.time(), point2(target.r(), check, at(target, "r", path))});
  }
  check.require(m.has_duration(), mp, "duration is missing");
  check.require(m.duration() > last_time, at(m, "duration", mp), "must be after the last target's time");
  out.duration = m.duration();
  return out;
}

LoadedScenario load_scenario_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw ScenarioError(path + ": is a directory, not a scenario file");
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > kMaxScenarioBytes) {
    throw ScenarioError(path + ": " + std::to_string(size) + " bytes, over the cap of " +
                        std::to_string(kMaxScenarioBytes));
  }
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": read error");
  return parse_scenario(text.str(), path);
}

}  // namespace fg::config
