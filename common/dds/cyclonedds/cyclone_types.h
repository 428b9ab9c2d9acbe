#pragma once
// The C types idlc generates from idl/fg_msgs.idl (build tree), and Cyclone DDS's C API.
#include <dds/dds.h>

extern "C" {
#include "cyclonedds_gen/fg_msgs.h"
}
