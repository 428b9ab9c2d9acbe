#pragma once
// Seeded worlds for judging arrival (`fgctl bench arrival`): a 10 m × 10 m field of one kind of
// primitive, or of all of them, with a start and three targets, each reachable from the one before
// in V_δ's free space (checked on a grid). Each world is a scenario file's text, so that any world
// can be written out and flown again by `fgctl sim` or `fgctl run`.
#include "common/config/scenario.h"

#include <cstdint>
#include <string>
#include <vector>

namespace fg::fgctl {

enum class WorldKind {
  kCircles,   // Assumption 6: every gap wider than the vehicle with margins
  kEllipses,  // Assumption 6
  kBoxes,     // Assumption 6, rotated boxes
  kPolygons,  // Assumption 6, convex polygons of 3 to 6 vertices
  kDense,     // Assumption 6, every primitive, twice as many, gaps just wide enough
  kWalls,     // not Assumption 6: rows of overlapping primitives (walls with ends), and single ones
};
const char* world_kind_name(WorldKind kind);  // "circles", ...
bool parse_world_kind(const std::string& name, WorldKind* kind);
bool satisfies_assumption_6(WorldKind kind);
std::vector<WorldKind> all_world_kinds();

struct ArrivalWorld {
  WorldKind kind = WorldKind::kCircles;
  std::uint64_t seed = 0;
  double sensing_radius = 0.0;
  std::string name;  // e.g. "arrival-boxes-s2.5-17"
  std::string text;  // the scenario file (protobuf text format)
  // Per target after the start: the length of the shortest way from the previous target through the
  // free space (FreeSpaceGrid, clearance δ_o) [m].
  std::vector<double> shortest_path_m;
};

// The same (kind, seed, sensing radius) gives the same world. Throws std::runtime_error if no
// world with reachable targets was found in a bounded number of tries (not seen).
ArrivalWorld generate_arrival_world(WorldKind kind, std::uint64_t seed, double sensing_radius);

}  // namespace fg::fgctl
