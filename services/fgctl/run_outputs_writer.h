#pragma once
// The run outputs of a distributed run (summary.json, trajectory.csv, figures), written the same way
// by `fgctl run` and `fgctl report`.
#include "common/config/scenario.h"
#include "common/record/topic_record.h"
#include "services/common/run_assembly.h"
#include "services/fgctl/supervisor.h"

#include <cstdint>
#include <string>
#include <vector>

namespace fg::fgctl {

struct RunDescription {
  std::string controller = "fg-nmpc";
  int horizon = 5;
  std::string mode = "lockstep";
  std::string vendor = "cyclonedds";
  // Distributed runs (RunSummary's fields of the same names); empty or 0 elsewhere.
  std::string run_id;
  int domain_id = 0;
  std::string vehicle_id;
  std::int64_t other_run_samples = 0;
  std::string dds_security;                            // RunSummary.dds_security
  std::vector<record::ForeignWriter> foreign_writers;  // RunSummary.foreign_writers
};

// The vendor of the services ("cyclonedds"), or each one's when they differ
// ("governor=cyclonedds,nmpc=fastdds,..."), from a record header (fgctl's own is left out).
std::string vendor_label(const record::RecordHeader& header);

// Writes summary.json (with `events`: the services that exited unasked) and trajectory.csv into
// out_dir and returns the summary.
record::RunSummary write_run_outputs(const services::RunAssembler& run, const config::LoadedScenario& scenario,
                                     const RunDescription& description, const std::string& out_dir,
                                     const std::vector<ServiceEvent>& events = {});

// Runs scripts/report.py on out_dir (figures/); false (with a message on stderr) when it cannot.
bool write_figures(const std::string& out_dir, bool quiet);

// Prints summary.json (--json) or the table.
void print_run(const record::RunSummary& summary, const std::string& out_dir, bool json);

}  // namespace fg::fgctl
