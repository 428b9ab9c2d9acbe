#pragma once
// The boundary check of every topic type (idl/fg_msgs.idl): both backends run it on each received
// sample and drop what fails (ReaderStatus::rejected, last_rejection); services may run it on what
// they send. A sample is valid when
//   - vehicle_id is 1..MAX_VEHICLE_ID printable characters, every text within MAX_TEXT;
//   - every number is finite (exceptions: the DSM parts and SafetyStatus::min_clearance_m may be
//     +/-infinity, e.g. for an empty map, but never NaN); seq, versions' companions, counts and
//     times that cannot be negative are not;
//   - every enum is one of its enumerators;
//   - every sequence is within its bound and the sizes agree with the dimensions they carry
//     (x.size() == state_dim, warm_states.size() == (horizon + 1) * state_dim, ...);
//   - obstacles have a unit quaternion (|q| within 1e-6 of 1), positive sizes for their kind, and
//     vertices (at least 3) only when they are convex polytopes.
#include "common/dds/messages.h"

#include <cstdint>
#include <optional>
#include <string>

namespace fg::dds {

// Each returns true when valid; otherwise false with the first violation, naming the field, in *why
// (when why is not null).
bool validate(const PlantState& msg, std::string* why);
bool validate(const ControlCommand& msg, std::string* why);
bool validate(const TargetReference& msg, std::string* why);
bool validate(const Obstacle& msg, std::string* why);
bool validate(const ObstacleMap& msg, std::string* why);
bool validate(const NmpcRequest& msg, std::string* why);
bool validate(const NmpcSolution& msg, std::string* why);
bool validate(const GovernorStatus& msg, std::string* why);
bool validate(const SafetyStatus& msg, std::string* why);

// The enumerator count of each API enum.
template <class E>
struct EnumCount;
template <>
struct EnumCount<CommandSource> {
  static constexpr std::int32_t value = kCommandSourceCount;
};
template <>
struct EnumCount<Decision> {
  static constexpr std::int32_t value = kDecisionCount;
};
template <>
struct EnumCount<SolverStatus> {
  static constexpr std::int32_t value = kSolverStatusCount;
};
template <>
struct EnumCount<ShapeKind> {
  static constexpr std::int32_t value = kShapeKindCount;
};

// A wire enum value (the raw integer a backend received) as the API enum; empty when it names no
// enumerator. Backends convert through this, so an out-of-range value never becomes an enum silently.
template <class E>
std::optional<E> enum_from_wire(std::int64_t raw) {
  if (raw < 0 || raw >= EnumCount<E>::value) return std::nullopt;
  return static_cast<E>(raw);
}

}  // namespace fg::dds
