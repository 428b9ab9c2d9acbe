#pragma once
// Which fastddsgen type and type support stand for each project struct, and the one switch from a
// run-time TypeId to the compile-time struct.
#include "common/dds/messages.h"
#include "common/dds/participant.h"

#include "fastdds_msgs/fg_msgsPubSubTypes.h"

#include <string>

namespace fg::dds::fastdds {

template <class T>
struct FastDdsBinding;
#define FG_FASTDDS_BINDING(T)                  \
  template <>                                  \
  struct FastDdsBinding<T> {                   \
    using Sample = fg::msg::T;                 \
    using PubSubType = fg::msg::T##PubSubType; \
  };
FG_FASTDDS_BINDING(PlantState)
FG_FASTDDS_BINDING(ControlCommand)
FG_FASTDDS_BINDING(TargetReference)
FG_FASTDDS_BINDING(ObstacleMap)
FG_FASTDDS_BINDING(NmpcRequest)
FG_FASTDDS_BINDING(NmpcSolution)
FG_FASTDDS_BINDING(GovernorStatus)
FG_FASTDDS_BINDING(SafetyStatus)
#undef FG_FASTDDS_BINDING

template <class T>
struct TypeTag {
  using type = T;
};

// Calls visitor(TypeTag<T>{}) with the struct T of `type`.
template <class Visitor>
decltype(auto) visit_type(TypeId type, Visitor&& visitor) {
  switch (type) {
    case TypeId::kPlantState:
      return visitor(TypeTag<PlantState>{});
    case TypeId::kControlCommand:
      return visitor(TypeTag<ControlCommand>{});
    case TypeId::kTargetReference:
      return visitor(TypeTag<TargetReference>{});
    case TypeId::kObstacleMap:
      return visitor(TypeTag<ObstacleMap>{});
    case TypeId::kNmpcRequest:
      return visitor(TypeTag<NmpcRequest>{});
    case TypeId::kNmpcSolution:
      return visitor(TypeTag<NmpcSolution>{});
    case TypeId::kGovernorStatus:
      return visitor(TypeTag<GovernorStatus>{});
    case TypeId::kSafetyStatus:
      return visitor(TypeTag<SafetyStatus>{});
  }
  throw DdsError("unknown message TypeId " + std::to_string(static_cast<int>(type)));
}

}  // namespace fg::dds::fastdds
