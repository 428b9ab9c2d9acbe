#pragma once
// Perception's loop: the ground-truth world of the scenario. It publishes the known obstacle map
// (fg/perception/obstacles, versioned): every obstacle, or with a sensing radius only those the
// vehicle has come within range of (the "a priori unknown environment"), a new version each time
// the vehicle discovers one. For every plant state it publishes the true clearance on the ground
// truth and the bounds the state and input broke (fg/safety/clearance). A lateness above zero
// (fault injection) publishes every map version that much later.
#include "common/dds/participant.h"
#include "common/geometry/sensed_world.h"
#include "services/common/control_stack.h"

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>

namespace fg::services {

class PerceptionLoop {
 public:
  using Clock = std::chrono::steady_clock;
  struct Endpoints {
    dds::Reader<dds::PlantState>* states;
    dds::Writer<dds::ObstacleMap>* maps;
    dds::Writer<dds::SafetyStatus>* safety;
  };
  // `first_version`: the version before the first map's (perception numbers its maps from its
  // monotonic clock, so that a restarted perception's maps are newer than its predecessor's).
  PerceptionLoop(const config::LoadedScenario& scenario, std::string vehicle_id, double sensing_radius,
                 Clock::duration lateness, std::uint64_t first_version, Endpoints endpoints);

  // Senses at the initial position and publishes the first map.
  void start();
  // The map versions due, then the next plant state if one comes within `wait`: its safety status,
  // and a new map when it revealed an obstacle. False when no state came.
  bool step(Clock::duration wait);
  // How long step() should wait: short while a late map is due.
  Clock::duration wait() const;

  std::uint64_t version() const { return version_; }

 private:
  struct Pending {
    Clock::time_point due;
    dds::ObstacleMap map;
  };
  void publish_due();
  void publish_map();

  const std::string vehicle_id_;
  const double sensing_radius_;
  const Clock::duration lateness_;
  const model::PlanarQuadrotor plant_;
  const geometry::ObstacleMap truth_;
  const Model::State initial_state_;
  geometry::SensedWorld sensed_;
  std::uint64_t version_;
  std::deque<Pending> pending_;  // map versions not yet published (lateness)
  Endpoints endpoints_;
};

}  // namespace fg::services
