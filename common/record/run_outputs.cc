#include "common/record/run_outputs.h"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <stdexcept>

namespace fg::record {

std::string fallback_reason_key(const std::string& reason) {
  static const std::regex number(R"(-?([1-9][0-9]*|0(?=\.))(\.[0-9]+)?(e[-+]?[0-9]+)?)");
  return std::regex_replace(reason, number, "#");
}

Stats statistics(std::vector<double> samples) {
  Stats s;
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  double sum = 0.0;
  for (double x : samples) sum += x;
  auto rank = [&](double q) {  // nearest rank
    const auto n = samples.size();
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
    return samples[std::min(n - 1, i == 0 ? 0 : i - 1)];
  };
  s.set_mean(sum / static_cast<double>(samples.size()));
  s.set_p50(rank(0.5));
  s.set_p99(rank(0.99));
  s.set_max(samples.back());
  return s;
}

void fill_world(const config::LoadedScenario& scenario, WorldSummary* world) {
  const auto& w = scenario.proto.world();
  for (int i = 0; i < w.obstacles_size(); ++i) {
    const auto& o = w.obstacles(i);
    auto* out = world->add_obstacles();
    out->set_name(scenario.obstacle_names[static_cast<std::size_t>(i)]);
    switch (o.shape_case()) {
      case config::Obstacle::kCircle:
        out->set_shape("circle");
        out->mutable_center()->CopyFrom(o.circle().center());
        out->set_radius(o.circle().radius());
        break;
      case config::Obstacle::kEllipse:
        out->set_shape("ellipse");
        out->mutable_center()->CopyFrom(o.ellipse().center());
        out->mutable_axes()->CopyFrom(o.ellipse().semi_axes());
        out->set_angle(o.ellipse().angle());
        break;
      case config::Obstacle::kBox:
        out->set_shape("box");
        out->mutable_center()->CopyFrom(o.box().center());
        out->mutable_size()->CopyFrom(o.box().size());
        out->set_angle(o.box().angle());
        break;
      case config::Obstacle::kPolygon: {
        out->set_shape("polygon");
        Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
        for (const auto& vertex : o.polygon().vertices()) {
          auto* pair = out->mutable_vertices()->add_values()->mutable_list_value();
          pair->add_values()->set_number_value(vertex.p(0));
          pair->add_values()->set_number_value(vertex.p(1));
          centroid += Eigen::Vector2d(vertex.p(0), vertex.p(1));
        }
        centroid /= static_cast<double>(o.polygon().vertices_size());
        out->add_center(centroid(0));
        out->add_center(centroid(1));
        break;
      }
      case config::Obstacle::SHAPE_NOT_SET:
        break;
    }
  }
  world->set_vehicle_radius(scenario.vehicle.collision_radius);
  world->set_sensing_radius(scenario.sensing_radius);
  auto* v = world->mutable_vehicle();
  const auto& p = scenario.vehicle;
  v->set_model(scenario.proto.vehicle().model());
  v->set_mass(p.mass);
  v->set_inertia(p.inertia);
  v->set_gravity(p.gravity);
  v->set_thrust_min(p.thrust_min);
  v->set_thrust_max(p.thrust_max);
  v->set_torque_min(p.torque_min);
  v->set_torque_max(p.torque_max);
  v->set_lateral_speed_max(p.lateral_speed_max);
}

void write_summary_json(const RunSummary& summary, const std::string& path) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(summary, &json, options);
  if (!status.ok()) throw std::runtime_error("summary.json: " + status.ToString());
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << json;
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace fg::record
