#pragma once
// Who wrote what a run recorded. Every recorded sample names its writer (GUID, hex); the run's own
// writers are those of fgctl's participants and of the participants of the processes fgctl started
// for this run (the run's id and the pid of one of them, in the identity every fgnmpc participant
// announces: participant.h). A recorded sample of any other writer passed the run filter (its
// writer copied the run's id off the wire) and so reached the readers of the loop: fgctl run says
// who, per topic, and fails the run.
#include "common/dds/participant.h"

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace fg::fgctl {

class RunWriters {
 public:
  RunWriters(std::uint64_t run_id, std::set<std::string> own_prefixes);

  // What discovery knows now; `run_pids`: every process fgctl started for the run so far.
  void learn(const std::vector<dds::DiscoveredParticipant>& participants, const std::set<int>& run_pids);
  // One recorded sample of `topic` by `writer`; true when its writer's participant is not known
  // yet: learn() what discovery knows soon, while the writer is there (a vendor may name a
  // participant a little after its first samples, and forget it soon after it is gone).
  bool count(const std::string& topic, const std::string& writer);

  struct Foreign {
    std::string topic;
    std::string writer;  // the participant, in words
    std::int64_t samples = 0;
  };
  // Whether a writer that wrote has a participant discovery has not shown yet.
  bool unresolved() const;
  // The recorded samples of writers not the run's, by topic and participant; a writer whose
  // participant discovery never showed is foreign too (the run's own are all discovered). A sample
  // whose writer the vendor did not name is not judged: Cyclone DDS names a writer only while it
  // is matched, and a killed service's last samples may be taken after it is gone.
  std::vector<Foreign> foreign() const;

 private:
  std::uint64_t run_id_;
  std::set<std::string> own_;                                            // GUID prefixes of the run's participants
  std::map<std::string, std::string> strangers_;                         // GUID prefix -> the participant in words
  std::map<std::pair<std::string, std::string>, std::int64_t> samples_;  // (topic, GUID prefix) -> count
  std::set<std::string> seen_;                                           // GUID prefixes that wrote
};

}  // namespace fg::fgctl
