#include "common/dds/fastdds/participant_qos.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <tinyxml2.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fg::dds::fastdds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kLoopback = "127.0.0.1";
// Discovery ports probed per initial peer: participant indices 0..31 on the domain, as many as
// Cyclone's loopback configuration uses (MaxAutoParticipantIndex 30); Fast DDS's default (4)
// would leave a fifth and sixth Fast DDS process on one domain unaware of each other.
constexpr std::uint32_t kInitialPeersRange = 32;
// Each UDP socket's receive buffer: 1 MiB, what Cyclone asks for by default (Fast DDS's 0 leaves the
// system's 208 KiB). A reader whose process is descheduled for a moment (the recorder under load)
// then finds its samples in the socket, not dropped there: a lockstep loop writes thousands of
// samples a second, more than the writers keep for retransmission. The kernel caps it at
// net.core.rmem_max.
constexpr std::uint32_t kSocketReceiveBuffer = 1u << 20;

rtps::Locator_t loopback_locator() {
  rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(locator, kLoopback);
  return locator;
}

// The loopback profile of docs/DDS-NOTES.md, in code: UDPv4 on 127.0.0.1 only, no built-in transports
// (no shared memory, no other interface), discovery by unicast to the loopback peer. Beyond that
// profile, metatraffic and user traffic get explicit loopback unicast locators: with none, Fast DDS
// adds the default multicast locator 239.255.0.1 and joins it on lo.
fdds::DomainParticipantQos loopback_qos() {
  fdds::DomainParticipantQos qos;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back(kLoopback);
  udp->maxInitialPeersRange = kInitialPeersRange;
  udp->receiveBufferSize = kSocketReceiveBuffer;
  qos.transport().user_transports.push_back(udp);
  qos.transport().use_builtin_transports = false;

  auto& builtin = qos.wire_protocol().builtin;
  builtin.initialPeersList.push_back(loopback_locator());
  builtin.metatrafficUnicastLocatorList.push_back(loopback_locator());
  qos.wire_protocol().default_unicast_locator_list.push_back(loopback_locator());
  return qos;
}

// The profile_name of the <participant> marked is_default_profile="true" in a profiles document,
// rooted (<dds><profiles>) or standalone (<profiles>).
std::optional<std::string> default_participant_profile(const tinyxml2::XMLDocument& document) {
  const tinyxml2::XMLElement* root = document.RootElement();
  const bool standalone = std::string(root->Name()) == "profiles";
  for (const tinyxml2::XMLElement* profiles = standalone ? root : root->FirstChildElement("profiles");
       profiles != nullptr; profiles = standalone ? nullptr : profiles->NextSiblingElement("profiles")) {
    for (const tinyxml2::XMLElement* participant = profiles->FirstChildElement("participant"); participant != nullptr;
         participant = participant->NextSiblingElement("participant")) {
      const char* name = participant->Attribute("profile_name");
      if (participant->BoolAttribute("is_default_profile") && name != nullptr) return std::string(name);
    }
  }
  return std::nullopt;
}

// Every element named `name` below `element`, depth first.
void find_all(tinyxml2::XMLElement* element, const char* name, std::vector<tinyxml2::XMLElement*>& found) {
  for (tinyxml2::XMLElement* child = element->FirstChildElement(); child != nullptr;
       child = child->NextSiblingElement()) {
    if (std::string(child->Name()) == name) found.push_back(child);
    find_all(child, name, found);
  }
}

// The initial peers given by host name, resolved now: each to its IPv4 address, and one that does
// not resolve left out, said on stderr. Fast DDS itself resolves every name when it loads a file and
// refuses the whole file when one does not resolve; between containers that is a peer not started
// yet or gone (a compose service's name exists only while its container runs), and a peer left out
// finds this participant itself when it starts, as Cyclone DDS's peers do. A list left empty is
// an error: Fast DDS would fall back to multicast discovery.
void resolve_initial_peers(tinyxml2::XMLDocument& document, const std::string& file) {
  std::vector<tinyxml2::XMLElement*> lists;
  find_all(document.RootElement(), "initialPeersList", lists);
  for (tinyxml2::XMLElement* list : lists) {
    int kept = 0, left_out = 0;
    std::vector<tinyxml2::XMLElement*> locators;
    for (tinyxml2::XMLElement* l = list->FirstChildElement("locator"); l != nullptr;
         l = l->NextSiblingElement("locator"))
      locators.push_back(l);
    for (tinyxml2::XMLElement* locator : locators) {
      tinyxml2::XMLElement* udp = locator->FirstChildElement("udpv4");
      tinyxml2::XMLElement* address = udp != nullptr ? udp->FirstChildElement("address") : nullptr;
      const char* text = address != nullptr ? address->GetText() : nullptr;
      in_addr numeric{};
      if (text == nullptr || inet_pton(AF_INET, text, &numeric) == 1) {
        ++kept;  // a numeric address, or not a UDPv4 name: Fast DDS's to judge
        continue;
      }
      addrinfo hints{};
      hints.ai_family = AF_INET;
      hints.ai_socktype = SOCK_DGRAM;
      addrinfo* found = nullptr;
      if (getaddrinfo(text, nullptr, &hints, &found) == 0 && found != nullptr) {
        char ip[INET_ADDRSTRLEN] = {};
        inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(found->ai_addr)->sin_addr, ip, sizeof ip);
        freeaddrinfo(found);
        address->SetText(ip);
        ++kept;
        continue;
      }
      if (found != nullptr) freeaddrinfo(found);
      std::fprintf(stderr,
                   "fastdds: initial peer '%s' of '%s' does not resolve (not up yet, or gone): left out; it finds "
                   "this participant when it starts\n",
                   text, file.c_str());
      list->DeleteChild(locator);
      ++left_out;
    }
    if (kept == 0 && left_out > 0)
      throw DdsError("Fast DDS profiles file '" + file + "': none of its " + std::to_string(left_out) +
                     " initial peers resolves, and without one Fast DDS would discover by multicast");
  }
}

// The file's own default participant profile, looked up by name: Fast DDS keeps one process-wide
// "default" over every file loaded, and a file without one would silently bring Fast DDS's
// built-in defaults (multicast on every interface), so a file without one is refused. The file is
// read with tinyxml2 first (its initial peers resolved, resolve_initial_peers) and handed to Fast
// DDS as text.
fdds::DomainParticipantQos file_qos(const std::string& file) {
  if (!std::ifstream(file).good()) throw DdsError("Fast DDS profiles file '" + file + "' cannot be read");
  tinyxml2::XMLDocument document;
  if (document.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) {
    throw DdsError("Fast DDS profiles file '" + file + "' is not valid XML: " + document.ErrorStr());
  }
  const std::optional<std::string> profile = default_participant_profile(document);
  if (!profile) {
    throw DdsError("Fast DDS profiles file '" + file + "' has no participant profile with is_default_profile=\"true\"");
  }
  resolve_initial_peers(document, file);
  tinyxml2::XMLPrinter text;
  document.Print(&text);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_string(text.CStr(), static_cast<std::size_t>(text.CStrSize() - 1)) !=
      ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS refused the profiles file '" + file + "'");
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(*profile, qos) != ReturnCode::RETCODE_OK) {
    throw DdsError("Fast DDS profiles file '" + file + "': participant profile '" + *profile +
                   "' was refused (see Fast DDS's log above)");
  }
  return qos;
}

}  // namespace

fdds::DomainParticipantQos participant_qos(const ParticipantConfig& config) {
  fdds::DomainParticipantQos qos = config.config_file.empty() ? loopback_qos() : file_qos(config.config_file);
  qos.name(config.name);
  if (config.security.enabled()) {  // the OMG DDS Security properties of Fast DDS's builtin plugins
    const auto file = [](const std::string& path) { return "file://" + path; };
    const std::pair<const char*, std::string> properties[] = {
        {"dds.sec.auth.plugin", "builtin.PKI-DH"},
        {"dds.sec.auth.builtin.PKI-DH.identity_ca", file(config.security.identity_ca)},
        {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file(config.security.identity_certificate)},
        {"dds.sec.auth.builtin.PKI-DH.private_key", file(config.security.private_key)},
        {"dds.sec.access.plugin", "builtin.Access-Permissions"},
        {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file(config.security.permissions_ca)},
        {"dds.sec.access.builtin.Access-Permissions.governance", file(config.security.governance)},
        {"dds.sec.access.builtin.Access-Permissions.permissions", file(config.security.permissions)},
        {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
    };
    for (const auto& [name, value] : properties) qos.properties().properties().emplace_back(name, value);
  }
  const std::string identity = encode_identity(own_identity(config));
  qos.user_data().data_vec(std::vector<rtps::octet>(identity.begin(), identity.end()));
  return qos;
}

}  // namespace fg::dds::fastdds
