#pragma once
// The run summary as a table on the terminal (`fgctl sim`, `fgctl run`, `fgctl report`).
#include "idl/run_summary.pb.h"

#include <string>

namespace fg::fgctl {

void print_summary(const record::RunSummary& s, const std::string& out_dir);

}  // namespace fg::fgctl
