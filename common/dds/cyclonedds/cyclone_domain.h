#pragma once
// Cyclone DDS domains of this process. A Cyclone domain is created once per process and domain id
// with its configuration (dds_create_domain); participants of the same id share it. DomainLease
// holds one reference; the domain is deleted with its last lease.
#include <string>

namespace fg::dds::cyclone {

// The built-in configuration: loopback only, no multicast (deploy/dds/cyclonedds-loopback.xml).
extern const char* const kLoopbackConfig;

class DomainLease {
 public:
  // config_file empty: kLoopbackConfig. Throws DdsError naming the file and Cyclone's complaint
  // when the file cannot be read or Cyclone refuses it, or when the domain already runs in this
  // process with another configuration.
  DomainLease(int domain_id, const std::string& config_file);
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

  int domain_id() const { return domain_id_; }

 private:
  int domain_id_;
};

}  // namespace fg::dds::cyclone
