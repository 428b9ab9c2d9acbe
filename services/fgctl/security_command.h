#pragma once
namespace fg::fgctl {
// `fgctl security create-keystore DIR` and `create-identity DIR NAME`: DDS Security keystores
// (common/dds/keystore.h).
int security_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
