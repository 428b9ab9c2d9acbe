#pragma once
// fg::dds structs <-> idlc's C types. to_wire builds a C sample that borrows the struct's storage
// (sequences point into its vectors, never released), valid until the next to_wire on the same
// scratch and while the struct lives: enough for dds_write, which serialises at once. from_wire
// copies out of a (loaned) C sample; it fails, saying why, on what cannot become the struct (an
// enum value that names no enumerator) and leaves every other check to validate().
#include "common/dds/cyclonedds/cyclone_types.h"
#include "common/dds/messages.h"

#include <string>
#include <vector>

namespace fg::dds::cyclone {

// Storage a C sample needs beyond the struct it borrows from (the obstacle map's element arrays).
struct WireScratch {
  std::vector<fg_msg_Obstacle> obstacles;
  std::vector<std::vector<fg_msg_Vertex>> vertices;
};

template <class T>
struct Wire;

#define FG_CYCLONE_WIRE(T)                                                           \
  template <>                                                                        \
  struct Wire<T> {                                                                   \
    using C = fg_msg_##T;                                                            \
    static const dds_topic_descriptor_t* descriptor() { return &fg_msg_##T##_desc; } \
    static void to_wire(const T& in, C* out, WireScratch* scratch);                  \
    static bool from_wire(const C& in, T* out, std::string* why);                    \
  };
FG_CYCLONE_WIRE(PlantState)
FG_CYCLONE_WIRE(ControlCommand)
FG_CYCLONE_WIRE(TargetReference)
FG_CYCLONE_WIRE(ObstacleMap)
FG_CYCLONE_WIRE(NmpcRequest)
FG_CYCLONE_WIRE(NmpcSolution)
FG_CYCLONE_WIRE(GovernorStatus)
FG_CYCLONE_WIRE(SafetyStatus)
#undef FG_CYCLONE_WIRE

}  // namespace fg::dds::cyclone
