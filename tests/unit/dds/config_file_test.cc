// check_config_file: every config file of deploy/dds passes; a file a vendor would answer with its
// defaults (every interface, multicast) is refused with the file and the reason named, before any
// vendor reads it; Participant::create refuses it the same way.
#include "common/dds/config_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fg::dds {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "config_file_test_" + name;
  std::ofstream(path) << text;
  return path;
}

// The message of the ConfigFileError `path` gives, or "" when it passes.
std::string refusal(const std::string& path, Vendor vendor) {
  try {
    check_config_file(path, vendor);
    return "";
  } catch (const ConfigFileError& e) {
    return e.what();
  }
}

void expect_refused(const std::string& path, Vendor vendor, const std::string& reason) {
  const std::string what = refusal(path, vendor);
  EXPECT_NE(what.find("'" + path + "'"), std::string::npos) << what;
  EXPECT_NE(what.find(reason), std::string::npos) << "expected '" << reason << "' in: " << what;
}

const char* const kCycloneGood =
    "<CycloneDDS><Domain Id=\"any\"><General><AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
const char* const kFastGood =
    "<dds><profiles><participant profile_name=\"p\" is_default_profile=\"true\"><rtps>"
    "<useBuiltinTransports>false</useBuiltinTransports><builtin><initialPeersList><locator><udpv4>"
    "<address>127.0.0.1</address></udpv4></locator></initialPeersList></builtin></rtps></participant>"
    "</profiles></dds>";

TEST(ConfigFile, EveryFileOfDeployPasses) {
  for (const auto& entry : std::filesystem::directory_iterator(FG_SOURCE_DIR "/deploy/dds")) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".xml") continue;
    const Vendor vendor = name.rfind("cyclonedds", 0) == 0 ? Vendor::kCycloneDds : Vendor::kFastDds;
    EXPECT_EQ(refusal(entry.path().string(), vendor), "") << name;
  }
  EXPECT_EQ(refusal(write_temp("cyclone_good.xml", kCycloneGood), Vendor::kCycloneDds), "");
  EXPECT_EQ(refusal(write_temp("fast_good.xml", kFastGood), Vendor::kFastDds), "");
}

TEST(ConfigFile, WhatIsNoFileIsRefusedForEitherVendor) {
  const std::string empty = write_temp("empty.xml", "");
  const std::string not_xml = write_temp("not_xml.xml", "<CycloneDDS><General>");
  const std::string directory = ::testing::TempDir() + "config_file_test_dir";
  std::filesystem::create_directories(directory);
  for (const Vendor vendor : {Vendor::kCycloneDds, Vendor::kFastDds}) {
    expect_refused("/nonexistent/fg.xml", vendor, "does not exist");
    expect_refused(directory, vendor, "is a directory");
    expect_refused("/dev/null", vendor, "is not a regular file");
    expect_refused(empty, vendor, "is empty");
    expect_refused(not_xml, vendor, "is not well-formed XML");
  }
  const std::string big = write_temp("big.xml", std::string(kMaxConfigFileBytes + 1, ' '));
  expect_refused(big, Vendor::kCycloneDds, "over the cap");
}

TEST(ConfigFile, CycloneFileMustTurnMulticastOffAndNameAPeer) {
  const auto cyclone = [](const std::string& general, const std::string& discovery) {
    return "<CycloneDDS><Domain Id=\"any\"><General>" + general + "</General><Discovery>" + discovery +
           "</Discovery></Domain></CycloneDDS>";
  };
  const std::string peers = "<Peers><Peer address=\"127.0.0.1\"/></Peers>";
  expect_refused(write_temp("c1.xml", cyclone("", peers)), Vendor::kCycloneDds, "does not set <AllowMulticast>false");
  expect_refused(write_temp("c2.xml", cyclone("<AllowMulticast>spdp</AllowMulticast>", peers)), Vendor::kCycloneDds,
                 "<AllowMulticast>spdp</AllowMulticast>, not false");
  expect_refused(write_temp("c3.xml", cyclone("<AllowMulticast>false</AllowMulticast>", "")), Vendor::kCycloneDds,
                 "names no <Peer");
  expect_refused(write_temp("c4.xml", kFastGood), Vendor::kCycloneDds, "not <CycloneDDS>");
}

TEST(ConfigFile, FastDdsProfileMustDropBuiltinTransportsAndNameAPeer) {
  const auto fast = [](const std::string& attributes, const std::string& rtps) {
    return "<dds><profiles><participant profile_name=\"p\"" + attributes + "><rtps>" + rtps +
           "</rtps></participant></profiles></dds>";
  };
  const std::string no_builtin = "<useBuiltinTransports>false</useBuiltinTransports>";
  const std::string peers =
      "<initialPeersList><locator><udpv4><address>127.0.0.1</address></udpv4></locator></initialPeersList>";
  const std::string is_default = " is_default_profile=\"true\"";
  expect_refused(write_temp("f1.xml", fast("", no_builtin + "<builtin>" + peers + "</builtin>")), Vendor::kFastDds,
                 "no participant profile with is_default_profile");
  expect_refused(write_temp("f2.xml", fast(is_default, "<builtin>" + peers + "</builtin>")), Vendor::kFastDds,
                 "<useBuiltinTransports>false");
  expect_refused(write_temp("f3.xml", fast(is_default, no_builtin)), Vendor::kFastDds, "initialPeersList");
  expect_refused(write_temp("f4.xml", fast(is_default, no_builtin + "<builtin>" + peers +
                                                           "<metatrafficMulticastLocatorList><locator><udpv4><address>"
                                                           "239.255.0.1</address></udpv4></locator>"
                                                           "</metatrafficMulticastLocatorList></builtin>")),
                 Vendor::kFastDds, "multicast locator");
}

TEST(ConfigFile, ParticipantCreateRefusesBeforeTheVendorReadsTheFile) {
  const std::string empty = write_temp("empty_participant.xml", "");
  for (const Vendor vendor : {Vendor::kCycloneDds, Vendor::kFastDds}) {
    ParticipantConfig config;
    config.vendor = vendor;
    config.config_file = empty;
    EXPECT_THROW(Participant::create(config), ConfigFileError) << vendor_name(vendor);
  }
}

}  // namespace
}  // namespace fg::dds
