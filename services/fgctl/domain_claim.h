#pragma once
// The DDS domain of a run, chosen so that two systems on one machine never meet. fgctl run joins a
// domain with its own participant, which carries the run's id and the time of its claim in its
// USER_DATA (dds::ParticipantIdentity), waits for discovery, and looks at who else is there. Any
// other participant makes the domain taken, except fgctl's own inspection tools (topic, node,
// record: they only watch) and a run that claimed it later: when two runs
// start at once each sees the other, and both agree that the earlier claim stays (equal claims:
// the lower run id) and the later one moves on. A run's services carry its id and no claim, so a
// domain where a system flies is always taken. The claim is a Cyclone DDS participant whatever the
// run's vendor: on loopback it found a participant of either vendor within 0.1 s every time (30 of
// 30), where a Fast DDS participant missed one in four even after 2.5 s (docs/FAULTS.md). With a
// DDS config file, which is one vendor's XML, the claim is of the config's vendor.
#include "common/dds/participant.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::fgctl {

// Who else is on a domain, as the run claiming it sees them.
struct DomainOccupancy {
  bool free = true;
  std::vector<std::string> occupants;  // those that make it taken, in words
  int later_claims = 0;                // runs that claimed it after this one (they move on)
  int inspectors = 0;                  // fgctl topic, node or record there: they watch, and take nothing
};

DomainOccupancy judge_domain(const std::vector<dds::DiscoveredParticipant>& others, std::uint64_t run_id,
                             std::int64_t claim_ns);

// An explicit domain that is taken, without --join.
class DomainTakenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DomainChoice {
  std::unique_ptr<dds::Participant> participant;  // the claim (Cyclone DDS), on the chosen domain; kept for the run
  std::vector<std::string> passed_over;           // "domain 0: NAME ..." for each domain found taken
  std::vector<std::string> joined;                // --join: who was already there
};

// `config` names the run (run_id, domain_claim_ns) and its DDS config file. With `domain`: that domain,
// refused (DomainTakenError) when taken unless `join`; without: the first free domain of
// first..232 (first..230 with DDS Security in `config`). Discovery is given `settle` on each domain tried. Throws
// dds::DdsError (vendor failure) and DomainTakenError (every domain taken).
DomainChoice claim_domain(dds::ParticipantConfig config, std::optional<int> domain, bool join, int first,
                          std::chrono::nanoseconds settle);

}  // namespace fg::fgctl
