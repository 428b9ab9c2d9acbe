#include "services/fgctl/domain_claim.h"

#include <tuple>
#include <utility>

namespace fg::fgctl {

namespace {

std::string describe(const dds::DiscoveredParticipant& p) {
  std::string out = "'" + (p.name.empty() ? std::string("?") : p.name) + "' (" + p.vendor;
  if (!p.identity) return out + ", not an fgnmpc participant)";
  out += ", pid " + std::to_string(p.identity->process_id) + " on " + p.identity->host;
  if (p.identity->run_id != 0) out += ", run " + dds::run_id_text(p.identity->run_id);
  return out + ")";
}

constexpr int kLastDomain = 232;

}  // namespace

DomainOccupancy judge_domain(const std::vector<dds::DiscoveredParticipant>& others, std::uint64_t run_id,
                             std::int64_t claim_ns) {
  DomainOccupancy out;
  for (const auto& p : others) {
    if (p.identity && run_id != 0 && p.identity->run_id == run_id) continue;  // the run's own
    // fgctl's inspection tools (topic, node, record: named fgctl or fgctl-record, of no run) only watch.
    if (p.identity && p.identity->run_id == 0 && p.identity->domain_claim_ns == 0 &&
        (p.name == "fgctl" || p.name == "fgctl-record")) {
      ++out.inspectors;
      continue;
    }
    const bool later_claim =
        p.identity && p.identity->domain_claim_ns != 0 &&
        std::make_tuple(p.identity->domain_claim_ns, p.identity->run_id) > std::make_tuple(claim_ns, run_id);
    if (later_claim) {
      ++out.later_claims;
      continue;
    }
    out.free = false;
    out.occupants.push_back(describe(p));
  }
  return out;
}

DomainChoice claim_domain(dds::ParticipantConfig config, std::optional<int> domain, bool join, int first,
                          std::chrono::nanoseconds settle) {
  DomainChoice choice;
  const int last = config.security.enabled() ? dds::kMaxSecureDomainId : kLastDomain;
  const int from = domain ? *domain : first, to = domain ? *domain : last;
  if (config.config_file.empty())
    config.vendor = dds::Vendor::kCycloneDds;  // a vendor's XML file is for that vendor only
  for (int d = from; d <= to; ++d) {
    config.domain_id = d;
    auto participant = dds::Participant::create(config);
    const DomainOccupancy occupancy =
        judge_domain(participant->discovered_participants(settle), config.run_id, config.domain_claim_ns);
    std::string occupants;
    for (const auto& o : occupancy.occupants) occupants += (occupants.empty() ? "" : ", ") + o;
    if (occupancy.free || join) {
      if (!occupancy.free) choice.joined = occupancy.occupants;
      choice.participant = std::move(participant);
      return choice;
    }
    choice.passed_over.push_back("domain " + std::to_string(d) + ": " + occupants);
    if (domain)
      throw DomainTakenError("domain " + std::to_string(d) + " is in use by " + occupants +
                             "; leave --domain out to take a free one, or add --join to fly there anyway");
  }
  throw DomainTakenError("no free domain in " + std::to_string(first) + ".." + std::to_string(last));
}

}  // namespace fg::fgctl
