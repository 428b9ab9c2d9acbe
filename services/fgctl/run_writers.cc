#include "services/fgctl/run_writers.h"

namespace fg::fgctl {

namespace {
constexpr std::size_t kPrefixDigits = 24;
}  // namespace

RunWriters::RunWriters(std::uint64_t run_id, std::set<std::string> own_prefixes)
    : run_id_(run_id), own_(std::move(own_prefixes)) {}

void RunWriters::learn(const std::vector<dds::DiscoveredParticipant>& participants, const std::set<int>& run_pids) {
  for (const auto& p : participants) {
    if (own_.count(p.guid_prefix) != 0) continue;
    const bool ours = p.identity && p.identity->run_id == run_id_ && run_pids.count(p.identity->process_id) != 0;
    if (ours) {
      own_.insert(p.guid_prefix);
      strangers_.erase(p.guid_prefix);
      continue;
    }
    std::string who = "'" + (p.name.empty() ? std::string("?") : p.name) + "' (" + p.vendor;
    if (p.identity)
      who += ", pid " + std::to_string(p.identity->process_id) + " on " + p.identity->host + ", run " +
             dds::run_id_text(p.identity->run_id);
    else who += ", not an fgnmpc participant";
    strangers_[p.guid_prefix] = who + ")";
  }
}

bool RunWriters::count(const std::string& topic, const std::string& writer) {
  if (writer.empty()) return false;  // unnamed: not judged (see foreign())
  const std::string prefix = writer.substr(0, kPrefixDigits);
  ++samples_[{topic, prefix}];
  seen_.insert(prefix);
  return own_.count(prefix) == 0 && strangers_.count(prefix) == 0;
}

bool RunWriters::unresolved() const {
  for (const auto& prefix : seen_)
    if (own_.count(prefix) == 0 && strangers_.count(prefix) == 0) return true;
  return false;
}

std::vector<RunWriters::Foreign> RunWriters::foreign() const {
  std::vector<Foreign> out;
  for (const auto& [key, n] : samples_) {
    const auto& [topic, prefix] = key;
    if (own_.count(prefix) != 0) continue;
    const auto stranger = strangers_.find(prefix);
    out.push_back(
        {topic, stranger != strangers_.end() ? stranger->second : "participant " + prefix + ", never seen in discovery",
         n});
  }
  return out;
}

}  // namespace fg::fgctl
