#include "services/fgctl/run_outputs_writer.h"

#include "common/record/run_outputs.h"
#include "services/fgctl/summary_table.h"

#include <google/protobuf/util/json_util.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <vector>

namespace fg::fgctl {

std::string vendor_label(const record::RecordHeader& header) {
  std::string first, all;
  bool mixed = false;
  for (const auto& [service, vendor] :
       std::map<std::string, std::string>(header.vendors().begin(), header.vendors().end())) {
    if (service == "fgctl") continue;
    if (first.empty()) first = vendor;
    mixed = mixed || vendor != first;
    all += (all.empty() ? "" : ",") + service + "=" + vendor;
  }
  return mixed ? all : first;
}

record::RunSummary write_run_outputs(const services::RunAssembler& run, const config::LoadedScenario& scenario,
                                     const RunDescription& d, const std::string& out_dir,
                                     const std::vector<ServiceEvent>& events) {
  std::filesystem::create_directories(out_dir);
  record::RunSummary summary = run.summary(scenario, d.controller, d.horizon, d.mode, d.vendor);
  summary.set_run_id(d.run_id);
  summary.set_domain_id(d.domain_id);
  summary.set_vehicle_id(d.vehicle_id);
  summary.set_other_run_samples(d.other_run_samples);
  summary.set_dds_security(d.dds_security);
  for (const auto& f : d.foreign_writers) *summary.add_foreign_writers() = f;
  for (const auto& e : events) {
    auto* out = summary.add_service_events();
    out->set_service(e.service);
    out->set_exit(e.exit);
    out->set_at_s(e.at_s);
    if (e.restarted_at_s) out->mutable_restarted_at_s()->set_number_value(*e.restarted_at_s);
    else out->mutable_restarted_at_s()->set_null_value(google::protobuf::NULL_VALUE);
  }
  record::write_summary_json(summary, out_dir + "/summary.json");
  record::write_trajectory_csv<services::Model>(run.result(scenario), out_dir + "/trajectory.csv");
  return summary;
}

namespace {
// scripts/report.py: $FG_REPORT_SCRIPT, else beside the binary (build/bin/../../scripts), else in the
// source tree fgctl was built from.
std::string report_script() {
  if (const char* env = std::getenv("FG_REPORT_SCRIPT")) return env;
  std::vector<std::filesystem::path> candidates;
  char exe[4096];
  if (const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1); n > 0) {
    exe[n] = '\0';
    candidates.push_back(std::filesystem::path(exe).parent_path() / ".." / ".." / "scripts" / "report.py");
  }
  candidates.push_back(std::filesystem::path(FG_SOURCE_DIR) / "scripts" / "report.py");
  for (const auto& candidate : candidates)
    if (std::filesystem::exists(candidate)) return std::filesystem::canonical(candidate).string();
  return {};
}
}  // namespace

bool write_figures(const std::string& out_dir, bool quiet) {
  const std::string script = report_script();
  if (script.empty()) {
    std::cerr << "report: scripts/report.py not found (set FG_REPORT_SCRIPT); no figures\n";
    return false;
  }
  const std::string command =
      "/usr/bin/python3 '" + script + "' '" + out_dir + "' --quiet" + (quiet ? " > /dev/null" : "");
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::cerr << "report: " << script << " failed (status " << status << "); no figures\n";
    return false;
  }
  return true;
}

void print_run(const record::RunSummary& summary, const std::string& out_dir, bool json) {
  if (json) {
    std::string text;
    google::protobuf::util::JsonPrintOptions print;
    print.preserve_proto_field_names = true;
    print.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(summary, &text, print);
    std::cout << text << '\n';
  } else {
    print_summary(summary, out_dir);
  }
}

}  // namespace fg::fgctl
