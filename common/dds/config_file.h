#pragma once
// A vendor config file (--dds-config) checked before the vendor reads it. A vendor given an empty
// file, a directory, or a file that names no peer falls back to its defaults (every interface,
// multicast on 239.255.0.1): the system refuses such a file instead, so it never talks beyond what
// a file of the project's kind (deploy/dds/) allows.
#include "common/dds/participant.h"

#include <cstdint>
#include <string>

namespace fg::dds {

// A config file that cannot be used; what() names the file and what is wrong with it.
class ConfigFileError : public DdsError {
 public:
  using DdsError::DdsError;
};

// Larger config files are refused unread (the project's own are under 2 KiB).
constexpr std::uintmax_t kMaxConfigFileBytes = 1 << 20;

// Throws ConfigFileError unless `path` is a readable regular file of at most kMaxConfigFileBytes,
// well-formed XML, and for `vendor`:
//  - Cyclone DDS: <AllowMulticast>false</AllowMulticast> (every one given) and at least one <Peer>;
//  - Fast DDS: a default participant profile (is_default_profile="true") with
//    <useBuiltinTransports>false</useBuiltinTransports>, at least one locator in <initialPeersList>,
//    and no multicast locator.
void check_config_file(const std::string& path, Vendor vendor);

}  // namespace fg::dds
