#include "common/dds/config_file.h"

#include <tinyxml2.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fg::dds {

namespace {

namespace fs = std::filesystem;

// Every element named `name` below `root`, depth first (Cyclone's and Fast DDS's files nest freely).
void collect(const tinyxml2::XMLElement* root, const char* name, std::vector<const tinyxml2::XMLElement*>& out) {
  for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Name(), name) == 0) out.push_back(e);
    collect(e, name, out);
  }
}

std::vector<const tinyxml2::XMLElement*> all(const tinyxml2::XMLElement* root, const char* name) {
  std::vector<const tinyxml2::XMLElement*> out;
  collect(root, name, out);
  return out;
}

std::string text_of(const tinyxml2::XMLElement* e) {
  const char* text = e->GetText();
  std::string s = text ? text : "";
  const auto first = s.find_first_not_of(" \t\r\n");
  const auto last = s.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? "" : s.substr(first, last - first + 1);
}

void check_cyclone(const std::string& path, const tinyxml2::XMLElement* root) {
  const auto refuse = [&](const std::string& why) {
    throw ConfigFileError("Cyclone DDS config '" + path + "' " + why +
                          " (Cyclone would use its defaults: every interface and multicast)");
  };
  if (std::strcmp(root->Name(), "CycloneDDS") != 0)
    refuse("has root <" + std::string(root->Name()) + ">, not <CycloneDDS>");
  const auto multicast = all(root, "AllowMulticast");
  if (multicast.empty()) refuse("does not set <AllowMulticast>false</AllowMulticast>");
  for (const auto* e : multicast)
    if (text_of(e) != "false") refuse("sets <AllowMulticast>" + text_of(e) + "</AllowMulticast>, not false");
  bool peer = false;
  for (const auto* e : all(root, "Peer")) peer = peer || (e->Attribute("address") && *e->Attribute("address"));
  if (!peer) refuse("names no <Peer address=...> for discovery");
}

void check_fastdds(const std::string& path, const tinyxml2::XMLElement* root) {
  const auto refuse = [&](const std::string& why) {
    throw ConfigFileError("Fast DDS profiles file '" + path + "' " + why +
                          " (Fast DDS would use its defaults: every interface, shared memory and multicast)");
  };
  const tinyxml2::XMLElement* profile = nullptr;
  for (const auto* p : all(root, "participant"))
    if (p->BoolAttribute("is_default_profile") && p->Attribute("profile_name")) profile = p;
  if (!profile) refuse("has no participant profile with is_default_profile=\"true\"");
  const auto builtin = all(profile, "useBuiltinTransports");
  if (builtin.empty() || text_of(builtin.front()) != "false")
    refuse("does not set <useBuiltinTransports>false</useBuiltinTransports> in its default profile");
  bool peer = false;
  for (const auto* list : all(profile, "initialPeersList")) peer = peer || !all(list, "locator").empty();
  if (!peer) refuse("names no locator in its default profile's <initialPeersList>");
  for (const char* list : {"metatrafficMulticastLocatorList", "defaultMulticastLocatorList", "multicastLocatorList"})
    for (const auto* e : all(root, list))
      if (!all(e, "locator").empty()) refuse("has a multicast locator in <" + std::string(list) + ">");
}

}  // namespace

void check_config_file(const std::string& path, Vendor vendor) {
  const std::string vendor_file = vendor == Vendor::kCycloneDds ? "Cyclone DDS config" : "Fast DDS profiles file";
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) throw ConfigFileError(vendor_file + " '" + path + "' does not exist");
  if (fs::is_directory(status)) throw ConfigFileError(vendor_file + " '" + path + "' is a directory, not a file");
  if (!fs::is_regular_file(status)) throw ConfigFileError(vendor_file + " '" + path + "' is not a regular file");
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) throw ConfigFileError(vendor_file + " '" + path + "' cannot be read: " + error.message());
  if (size == 0) throw ConfigFileError(vendor_file + " '" + path + "' is empty");
  if (size > kMaxConfigFileBytes) {
    throw ConfigFileError(vendor_file + " '" + path + "' is " + std::to_string(size) + " bytes, over the cap of " +
                          std::to_string(kMaxConfigFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) throw ConfigFileError(vendor_file + " '" + path + "' cannot be read");
  tinyxml2::XMLDocument document;
  const std::string xml = text.str();
  if (document.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS || document.RootElement() == nullptr) {
    throw ConfigFileError(vendor_file + " '" + path + "' is not well-formed XML: " +
                          (document.ErrorStr() ? document.ErrorStr() : "no root element"));
  }
  if (vendor == Vendor::kCycloneDds) check_cyclone(path, document.RootElement());
  else check_fastdds(path, document.RootElement());
}

}  // namespace fg::dds
