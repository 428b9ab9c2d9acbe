#pragma once
// The project's structs (common/dds/messages.h, fg::dds) to and from fastddsgen's types of
// idl/fg_msgs.idl (fg::msg), field by field; enumerations travel as their integer values.
#include "common/dds/messages.h"

#include "fastdds_msgs/fg_msgs.h"

#include <string>

namespace fg::dds::fastdds {

// Throws DdsError when a string does not fit its IDL bound (the generated bounded strings would
// truncate it silently) or holds a NUL character (CDR strings end at the first one).
void to_vendor(const PlantState& in, fg::msg::PlantState* out);
void to_vendor(const ControlCommand& in, fg::msg::ControlCommand* out);
void to_vendor(const TargetReference& in, fg::msg::TargetReference* out);
void to_vendor(const ObstacleMap& in, fg::msg::ObstacleMap* out);
void to_vendor(const NmpcRequest& in, fg::msg::NmpcRequest* out);
void to_vendor(const NmpcSolution& in, fg::msg::NmpcSolution* out);
void to_vendor(const GovernorStatus& in, fg::msg::GovernorStatus* out);
void to_vendor(const SafetyStatus& in, fg::msg::SafetyStatus* out);

// False, with the reason in *why, when an enumerator received on the wire is outside its
// enumeration; the range is checked on the raw integer, before it becomes an fg::dds enum.
bool from_vendor(const fg::msg::PlantState& in, PlantState* out, std::string* why);
bool from_vendor(const fg::msg::ControlCommand& in, ControlCommand* out, std::string* why);
bool from_vendor(const fg::msg::TargetReference& in, TargetReference* out, std::string* why);
bool from_vendor(const fg::msg::ObstacleMap& in, ObstacleMap* out, std::string* why);
bool from_vendor(const fg::msg::NmpcRequest& in, NmpcRequest* out, std::string* why);
bool from_vendor(const fg::msg::NmpcSolution& in, NmpcSolution* out, std::string* why);
bool from_vendor(const fg::msg::GovernorStatus& in, GovernorStatus* out, std::string* why);
bool from_vendor(const fg::msg::SafetyStatus& in, SafetyStatus* out, std::string* why);

}  // namespace fg::dds::fastdds
