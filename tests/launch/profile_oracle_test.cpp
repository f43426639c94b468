// The profile tt-launch renders for a host, read back by Fast DDS's own XML parser (the independent oracle:
// what the participants will actually get): every host's UDP whitelist is its addresses, clients and
// super-clients list both servers with their GUID prefixes and locators, each server has its own prefix and
// locator and lists the other server, and a client's metatraffic locator is its host's first address.

#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include "installation_fixture.hpp"
#include "tt/launch/installation.hpp"

namespace {

using eprosima::fastrtps::ParticipantAttributes;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::GuidPrefix_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::xmlparser::XMLP_ret;
using eprosima::fastrtps::xmlparser::XMLProfileManager;
using tt_test::InstallationFile;
namespace fs = std::filesystem;

/// Fast DDS's server prefix convention, from its bytes: 'D' 'S' <index> '_' 'E' 'P' 'R' 'O' 'S' 'I' 'M' 'A'.
GuidPrefix_t server_prefix(unsigned char index) {
  GuidPrefix_t prefix;
  const char bytes[12] = {'D', 'S', static_cast<char>(index), '_', 'E', 'P', 'R', 'O', 'S', 'I', 'M', 'A'};
  std::memcpy(prefix.value, bytes, sizeof bytes);
  return prefix;
}

struct Endpoint {
  std::string address;
  uint32_t port;
  bool operator==(const Endpoint&) const = default;
};

std::vector<Endpoint> endpoints(const eprosima::fastrtps::rtps::LocatorList_t& list) {
  std::vector<Endpoint> out;
  for (const Locator_t& l : list) out.push_back({IPLocator::toIPv4string(l), l.port});
  return out;
}

class RenderedProfile : public InstallationFile {
 protected:
  void TearDown() override {
    XMLProfileManager::DeleteInstance();
    InstallationFile::TearDown();
  }

  /// Renders HOST's profile of INST, loads it into a fresh XMLProfileManager and returns PROFILE's attributes.
  ParticipantAttributes load(const tt::launch::Installation& inst, const std::string& host, const std::string& profile) {
    const fs::path file = dir_ / ("profile-" + host + ".xml");
    std::ofstream(file) << tt::launch::render_profile(inst, inst.host(host));
    XMLProfileManager::DeleteInstance();  // one host's profiles at a time: the names are the same in each
    EXPECT_EQ(XMLProfileManager::loadXMLFile(file.string()), XMLP_ret::XML_OK) << file;
    ParticipantAttributes attributes;
    EXPECT_EQ(XMLProfileManager::fillParticipantAttributes(profile, attributes), XMLP_ret::XML_OK) << profile;
    return attributes;
  }

  static std::vector<std::string> whitelist(const ParticipantAttributes& attributes) {
    EXPECT_EQ(attributes.rtps.userTransports.size(), 1U);
    EXPECT_FALSE(attributes.rtps.useBuiltinTransports);
    if (attributes.rtps.userTransports.empty()) return {};
    const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
        attributes.rtps.userTransports.front());
    EXPECT_NE(udp, nullptr) << "the transport is not UDPv4";
    return udp ? udp->interfaceWhiteList : std::vector<std::string>{};
  }
};

TEST_F(RenderedProfile, ClientsListBothServersAndWhitelistTheirHostOnly) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  for (const std::string host : {"rig", "ctl", "ops", "spare"}) {
    for (const auto& [profile, protocol] : {std::pair{"tt_multihost", DiscoveryProtocol_t::CLIENT},
                                            std::pair{"tt_multihost_super", DiscoveryProtocol_t::SUPER_CLIENT}}) {
      SCOPED_TRACE(host + " " + profile);
      const ParticipantAttributes a = load(inst, host, profile);
      EXPECT_EQ(whitelist(a), inst.host(host).addresses);
      EXPECT_EQ(a.rtps.builtin.discovery_config.discoveryProtocol, protocol);
      const auto& servers = a.rtps.builtin.discovery_config.m_DiscoveryServers;
      ASSERT_EQ(servers.size(), 2U);
      EXPECT_EQ(servers.front().guidPrefix, server_prefix(0));
      EXPECT_EQ(endpoints(servers.front().metatrafficUnicastLocatorList), (std::vector<Endpoint>{{"10.9.0.30", 11811}}));
      EXPECT_EQ(servers.back().guidPrefix, server_prefix(1));
      EXPECT_EQ(endpoints(servers.back().metatrafficUnicastLocatorList), (std::vector<Endpoint>{{"10.9.0.21", 11899}}));
      // Its own discovery locator: the host's first address, the port left to the domain's RTPS port rule.
      EXPECT_EQ(endpoints(a.rtps.builtin.metatrafficUnicastLocatorList),
                (std::vector<Endpoint>{{inst.host(host).addresses.front(), 0}}));
    }
  }
}

TEST_F(RenderedProfile, EachServerHasItsPrefixAndLocatorAndListsTheOther) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  const ParticipantAttributes primary = load(inst, "ops", "tt_ds_primary");
  EXPECT_EQ(primary.rtps.builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::SERVER);
  EXPECT_EQ(primary.rtps.prefix, server_prefix(0));
  EXPECT_EQ(endpoints(primary.rtps.builtin.metatrafficUnicastLocatorList), (std::vector<Endpoint>{{"10.9.0.30", 11811}}));
  EXPECT_EQ(whitelist(primary), (std::vector<std::string>{"10.9.0.30"}));
  ASSERT_EQ(primary.rtps.builtin.discovery_config.m_DiscoveryServers.size(), 1U);
  EXPECT_EQ(primary.rtps.builtin.discovery_config.m_DiscoveryServers.front().guidPrefix, server_prefix(1));

  // The backup's profile lists the primary (and only it): the two exchange everything they learn.
  const ParticipantAttributes backup = load(inst, "ctl", "tt_ds_backup");
  EXPECT_EQ(backup.rtps.builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::SERVER);
  EXPECT_EQ(backup.rtps.prefix, server_prefix(1));
  EXPECT_EQ(endpoints(backup.rtps.builtin.metatrafficUnicastLocatorList), (std::vector<Endpoint>{{"10.9.0.21", 11899}}));
  EXPECT_EQ(whitelist(backup), (std::vector<std::string>{"10.9.0.20", "10.9.0.21"}));
  const auto& listed = backup.rtps.builtin.discovery_config.m_DiscoveryServers;
  ASSERT_EQ(listed.size(), 1U);
  EXPECT_EQ(listed.front().guidPrefix, server_prefix(0));
  EXPECT_EQ(endpoints(listed.front().metatrafficUnicastLocatorList), (std::vector<Endpoint>{{"10.9.0.30", 11811}}));
}

TEST_F(RenderedProfile, SingleServerInstallationGivesClientsOneServerAndThePrimaryNoPeer) {
  nlohmann::json j = tt_test::example_installation();
  j["discovery_servers"].erase(1);
  const auto inst = tt::launch::load_installation(write(j));
  const ParticipantAttributes client = load(inst, "ctl", "tt_multihost");
  ASSERT_EQ(client.rtps.builtin.discovery_config.m_DiscoveryServers.size(), 1U);
  EXPECT_EQ(client.rtps.builtin.discovery_config.m_DiscoveryServers.front().guidPrefix, server_prefix(0));
  const ParticipantAttributes primary = load(inst, "ops", "tt_ds_primary");
  EXPECT_TRUE(primary.rtps.builtin.discovery_config.m_DiscoveryServers.empty());
}

}  // namespace
