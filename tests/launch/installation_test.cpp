// tt::launch::load_installation, host_deployment and render_host: what an installation file must contain, how
// each bad field is refused (named), what one host runs, and the folders --render writes. The oracles are the
// format in deploy/multihost/README.md, load_deployment (a rendered deployment.json is a deployment) and
// Fast DDS's GUID prefix convention written out byte by byte.

#include <algorithm>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "installation_fixture.hpp"
#include "tt/launch/deployment.hpp"
#include "tt/launch/installation.hpp"

namespace {

using nlohmann::json;
using tt_test::InstallationFile;
namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(InstallationFile, ExampleParsesWithEveryField) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  EXPECT_EQ(inst.name, "lab");
  EXPECT_EQ(inst.profile, "tt_multihost");  // the default
  EXPECT_EQ(inst.domain_id, 150);
  EXPECT_EQ(inst.time_base, "sim");
  EXPECT_EQ(inst.rig_backend, "bridge");
  EXPECT_EQ(inst.host_names(), (std::vector<std::string>{"rig", "ctl", "ops", "spare"}));
  ASSERT_EQ(inst.discovery_servers.size(), 2U);
  EXPECT_EQ(inst.discovery_servers[1].host, "ctl");
  EXPECT_EQ(inst.discovery_servers[1].address, "10.9.0.21");
  EXPECT_EQ(inst.discovery_servers[1].port, 11899);
  EXPECT_EQ(inst.discovery_servers[0].profile(), "tt_ds_primary");
  EXPECT_EQ(inst.discovery_servers[1].profile(), "tt_ds_backup");
  EXPECT_TRUE(inst.host("rig").has_rig());
  EXPECT_FALSE(inst.host("ctl").has_rig());
  EXPECT_DOUBLE_EQ(inst.host("ctl").processes[1].spec.start_delay_s, 1.5);
  EXPECT_EQ(inst.host("ops").processes[0].profile, "tt_multihost_super");
}

TEST_F(InstallationFile, ShippedExampleIsValid) {
  const auto inst = tt::launch::load_installation(fs::path(TT_SOURCE_DIR) / "deploy/multihost/hosts.json");
  EXPECT_EQ(inst.host_names(), (std::vector<std::string>{"rig", "ctl", "ops"}));
  EXPECT_TRUE(tt::launch::is_installation_file(fs::path(TT_SOURCE_DIR) / "deploy/multihost/hosts.json"));
  EXPECT_FALSE(tt::launch::is_installation_file(fs::path(TT_SOURCE_DIR) / "deploy/deployments/twin.json"));
}

TEST_F(InstallationFile, GuidPrefixIsDsIndexEprosimaInBytes) {
  // fastdds discovery's convention: the 12 bytes 'D' 'S' <id> '_' 'E' 'P' 'R' 'O' 'S' 'I' 'M' 'A'.
  for (std::size_t index : {0U, 1U}) {
    const unsigned char bytes[12] = {'D', 'S', static_cast<unsigned char>(index), '_', 'E', 'P', 'R', 'O', 'S', 'I', 'M', 'A'};
    std::string expected;
    for (unsigned char c : bytes) {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%02x", c);
      if (!expected.empty()) expected += '.';
      expected += hex;
    }
    tt::launch::DiscoveryServer server;
    server.index = index;
    EXPECT_EQ(server.guid_prefix(), expected);
  }
}

struct Refusal {
  const char* what;
  std::function<void(json&)> mutate;
  const char* message;  ///< must appear in the refusal: the field, and what is wrong with it
};

TEST_F(InstallationFile, EveryBadFieldIsRefusedAndNamed) {
  const std::vector<Refusal> cases{
      {"no profile_file", [](json& j) { j.erase("profile_file"); }, "profile_file: missing"},
      {"missing template", [](json& j) { j["profile_file"] = "nowhere.xml"; }, "profile_file: "},
      {"domain id not an integer", [](json& j) { j["domain_id"] = "x"; }, "domain_id: must be an integer"},
      {"domain id out of range", [](json& j) { j["domain_id"] = 233; }, "domain_id: must be in 0..232"},
      {"time base", [](json& j) { j["time_base"] = "fast"; }, "time_base: must be \"wall\" or \"sim\""},
      {"rig backend", [](json& j) { j["rig_backend"] = "hydraulic"; }, "rig_backend: must be \"twin\" or \"bridge\""},
      {"missing mechanism", [](json& j) { j["mechanism"] = "nowhere.json"; }, "mechanism: "},
      {"no hosts", [](json& j) { j.erase("hosts"); }, "hosts: missing"},
      {"empty hosts", [](json& j) { j["hosts"] = json::array(); }, "hosts: must be a non-empty array"},
      {"host not an object", [](json& j) { j["hosts"][3] = 7; }, "hosts[3]: must be an object"},
      {"host without a name", [](json& j) { j["hosts"][1].erase("name"); }, "hosts[1].name: missing"},
      {"host name twice", [](json& j) { j["hosts"][3]["name"] = "ctl"; }, "hosts[3].name: \"ctl\" is used twice"},
      {"host without addresses", [](json& j) { j["hosts"][0].erase("addresses"); }, "hosts[0].addresses: missing"},
      {"empty addresses", [](json& j) { j["hosts"][0]["addresses"] = json::array(); }, "hosts[0].addresses: must be a non-empty array"},
      {"address out of range", [](json& j) { j["hosts"][1]["addresses"][1] = "10.9.0.256"; },
       "hosts[1].addresses[1]: '10.9.0.256' is not an IPv4 address"},
      {"address too short", [](json& j) { j["hosts"][0]["addresses"][0] = "10.9.0"; }, "hosts[0].addresses[0]: '10.9.0' is not"},
      {"address not a string", [](json& j) { j["hosts"][0]["addresses"][0] = 10; }, "hosts[0].addresses[0]: '' is not"},
      {"process without a name", [](json& j) { j["hosts"][1]["processes"][0].erase("name"); }, "hosts[1].processes[0].name: missing"},
      {"process name twice", [](json& j) { j["hosts"][1]["processes"][1]["name"] = "ik"; },
       "hosts[1].processes[1].name: \"ik\" is used twice on this host"},
      {"rig flag not a boolean", [](json& j) { j["hosts"][0]["processes"][0]["rig"] = "yes"; },
       "hosts[0].processes[0].rig: must be true or false"},
      {"negative start delay", [](json& j) { j["hosts"][1]["processes"][1]["start_delay_s"] = -1; },
       "hosts[1].processes[1].start_delay_s: must be a number of seconds"},
      {"process profile empty", [](json& j) { j["hosts"][2]["processes"][0]["profile"] = ""; },
       "hosts[2].processes[0].profile: must be a non-empty string"},
      {"process args", [](json& j) { j["hosts"][0]["processes"][0]["args"] = "--x"; }, "hosts[0].processes[0].args: must be an array"},
      {"no servers", [](json& j) { j.erase("discovery_servers"); }, "discovery_servers: missing"},
      {"three servers", [](json& j) { j["discovery_servers"].push_back(j["discovery_servers"][0]); },
       "discovery_servers: at most 2"},
      {"server on no host", [](json& j) { j["discovery_servers"][0]["host"] = "lab"; },
       "discovery_servers[0].host: no host named \"lab\""},
      {"server address missing", [](json& j) { j["discovery_servers"][1].erase("address"); }, "discovery_servers[1].address: missing"},
      {"server address not IPv4", [](json& j) { j["discovery_servers"][1]["address"] = "ctl.local"; },
       "discovery_servers[1].address: 'ctl.local' is not an IPv4 address"},
      {"server address of another host", [](json& j) { j["discovery_servers"][1]["address"] = "10.9.0.30"; },
       "discovery_servers[1].address: 10.9.0.30 is not one of host \"ctl\"'s addresses"},
      {"server port 0", [](json& j) { j["discovery_servers"][0]["port"] = 0; }, "discovery_servers[0].port: must be in 1..65535"},
      {"server port too high", [](json& j) { j["discovery_servers"][0]["port"] = 65536; }, "discovery_servers[0].port: must be in 1..65535"},
      {"two servers on one host and port",
       [](json& j) {
         j["discovery_servers"][1] = {{"host", "ops"}, {"address", "10.9.0.30"}, {"port", 11811}};
       },
       "discovery_servers[1].port: 11811 is also discovery_servers[0]'s on host \"ops\""},
      {"server name twice", [](json& j) { j["discovery_servers"][1]["name"] = "primary"; },
       "discovery_servers[1].name: \"primary\" is used twice"},
      {"server name clashes with a process",
       [](json& j) { j["hosts"][1]["processes"][0]["name"] = "discovery-backup"; },
       "discovery_servers[1].name: the process name \"discovery-backup\" is taken on host \"ctl\""},
      {"no rig", [](json& j) { j["hosts"][0]["processes"][0].erase("rig"); }, "hosts: exactly one host must carry the rig"},
      {"two rig hosts", [](json& j) { j["hosts"][1]["processes"][0]["rig"] = true; }, "hosts: exactly one host must carry the rig"},
  };
  for (const Refusal& c : cases) {
    json j = tt_test::example_installation();
    c.mutate(j);
    const std::string message = refusal(write(j));
    EXPECT_NE(message.find(c.message), std::string::npos) << c.what << ": " << message;
    EXPECT_EQ(message.rfind((dir_ / "hosts.json").string(), 0), 0U) << c.what << ": the file is not named: " << message;
  }
}

TEST_F(InstallationFile, UnreadableOrMalformedFileIsRefused) {
  EXPECT_NE(refusal(dir_ / "none.json").find("cannot be read"), std::string::npos);
  EXPECT_NE(refusal(write_text("{\"hosts\": [")).find("not valid JSON"), std::string::npos);
  EXPECT_NE(refusal(write_text("[1, 2]")).find("(top level): must be an object"), std::string::npos);
}

TEST_F(InstallationFile, UnknownHostIsRefusedListingTheHosts) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  try {
    (void)inst.host("lab");
    ADD_FAILURE() << "host lab was found";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no host named \"lab\" (hosts: rig, ctl, ops, spare)"), std::string::npos) << e.what();
  }
}

TEST_F(InstallationFile, HostRunsItsServersFirstThenTheRigThenTheOthers) {
  json j = tt_test::example_installation();
  // A rig host that also carries the primary server and a tool: servers, rig, others, whatever the file order.
  j["hosts"][0]["processes"] = json::parse(R"([{"name": "echo", "executable": "ttctl", "args": ["echo"]},
                                               {"name": "bridge", "executable": "tt-bridge", "rig": true}])");
  j["discovery_servers"][0] = {{"host", "rig"}, {"address", "10.9.0.10"}};
  const auto inst = tt::launch::load_installation(write(j));
  const fs::path profile = dir_ / "run" / "profile.xml";
  const auto d = tt::launch::host_deployment(inst, inst.host("rig"), profile);
  ASSERT_EQ(d.processes.size(), 3U);
  EXPECT_EQ(d.processes[0].name, "discovery-primary");
  EXPECT_EQ(d.processes[0].executable, "fast-discovery-server");
  EXPECT_EQ(d.processes[0].args, (std::vector<std::string>{"-x", "tt_ds_primary@" + profile.string()}));
  EXPECT_TRUE(d.processes[0].redundant);  // the backup on ctl carries discovery on if it dies
  EXPECT_EQ(d.processes[1].name, "bridge");
  EXPECT_EQ(d.processes[2].name, "echo");
  EXPECT_FALSE(d.processes[1].redundant);
  EXPECT_EQ(d.rig_backend, "bridge");
  EXPECT_EQ(d.profile_file, profile);
  EXPECT_EQ(d.profile, "tt_multihost");
  EXPECT_EQ(d.domain_id, 150);
  EXPECT_EQ(d.time_base, "sim");
  EXPECT_EQ(d.mechanism_file, fs::path(TT_SOURCE_DIR "/deploy/mechanism/paper_rig.json"));
}

TEST_F(InstallationFile, HostWithoutRigClaimsNoBackendAndKeepsPerProcessProfile) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  const auto ops = tt::launch::host_deployment(inst, inst.host("ops"), dir_ / "p.xml");
  EXPECT_FALSE(ops.has_rig());
  ASSERT_EQ(ops.processes.size(), 2U);
  EXPECT_EQ(ops.processes[1].env.at("TT_DDS_PROFILE"), "tt_multihost_super");
  const auto ctl = tt::launch::host_deployment(inst, inst.host("ctl"), dir_ / "p.xml");
  ASSERT_EQ(ctl.processes.size(), 3U);
  EXPECT_DOUBLE_EQ(ctl.processes[2].start_delay_s, 1.5);
  EXPECT_TRUE(tt::launch::host_deployment(inst, inst.host("spare"), dir_ / "p.xml").processes.empty());
}

TEST_F(InstallationFile, SingleServerIsNotRedundant) {
  json j = tt_test::example_installation();
  j["discovery_servers"].erase(1);
  const auto inst = tt::launch::load_installation(write(j));
  const auto ops = tt::launch::host_deployment(inst, inst.host("ops"), dir_ / "p.xml");
  ASSERT_EQ(ops.processes[0].name, "discovery-primary");
  EXPECT_FALSE(ops.processes[0].redundant);  // the only server: when it dies the host's launcher stops
}

TEST_F(InstallationFile, RenderedDeploymentIsTheHostsProcessesAsADeploymentFile) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  const fs::path out = dir_ / "out";
  for (const auto& h : inst.hosts) tt::launch::render_host(inst, h, out / h.name);

  const auto rig = tt::launch::load_deployment(out / "rig" / "deployment.json");
  EXPECT_EQ(rig.rig_backend, "bridge");
  ASSERT_EQ(rig.processes.size(), 1U);
  EXPECT_EQ(rig.processes[0].args, (std::vector<std::string>{"--controller", "10.9.1.2:502"}));
  EXPECT_EQ(rig.profile_file, out / "rig" / "profile.xml");
  EXPECT_EQ(rig.mechanism_file, out / "rig" / "mechanism.json");
  EXPECT_EQ(slurp(rig.mechanism_file), slurp(TT_SOURCE_DIR "/deploy/mechanism/paper_rig.json"));
  EXPECT_EQ(rig.domain_id, 150);
  EXPECT_EQ(rig.time_base, "sim");

  const auto ctl = tt::launch::load_deployment(out / "ctl" / "deployment.json");
  EXPECT_FALSE(ctl.has_rig());
  ASSERT_EQ(ctl.processes.size(), 2U);  // the servers are not in it: they have their scripts
  EXPECT_EQ(ctl.processes[1].name, "planner");
  EXPECT_DOUBLE_EQ(ctl.processes[1].start_delay_s, 1.5);
  const auto ops = tt::launch::load_deployment(out / "ops" / "deployment.json");
  EXPECT_EQ(ops.processes[0].env.at("TT_DDS_PROFILE"), "tt_multihost_super");
  EXPECT_FALSE(fs::exists(out / "spare" / "deployment.json"));  // nothing to run there
  EXPECT_TRUE(fs::exists(out / "spare" / "profile.xml"));

  const std::string script = slurp(out / "ctl" / "discovery-backup.sh");
  EXPECT_NE(script.find("exec fastdds discovery -x \"tt_ds_backup@$PWD/profile.xml\""), std::string::npos) << script;
  EXPECT_NE(script.find("listening on 10.9.0.21:11899"), std::string::npos) << script;
  EXPECT_TRUE((fs::status(out / "ctl" / "discovery-backup.sh").permissions() & fs::perms::owner_exec) != fs::perms::none);
  EXPECT_FALSE(fs::exists(out / "rig" / "discovery-primary.sh"));
  EXPECT_TRUE(fs::exists(out / "ops" / "discovery-primary.sh"));

  const std::string env = slurp(out / "ctl" / "dds.env");
  const std::string profile = (out / "ctl" / "profile.xml").string();
  EXPECT_EQ(env, "FASTRTPS_DEFAULT_PROFILES_FILE=" + profile + "\nTT_DDS_PROFILE_FILE=" + profile +
                     "\nTT_DDS_PROFILE=tt_multihost\nTT_DOMAIN_ID=150\nTT_TIME_BASE=sim\nTT_RIG_BACKEND=bridge\n"
                     "TT_MECHANISM_FILE=" + (out / "ctl" / "mechanism.json").string() + "\n");
}

TEST_F(InstallationFile, RenderingTwiceGivesTheSameFiles) {
  const auto inst = tt::launch::load_installation(write(tt_test::example_installation()));
  tt::launch::render_host(inst, inst.host("ctl"), dir_ / "a");
  tt::launch::render_host(inst, inst.host("ctl"), dir_ / "a");
  tt::launch::render_host(inst, inst.host("ctl"), dir_ / "b");
  EXPECT_EQ(slurp(dir_ / "a" / "profile.xml"), slurp(dir_ / "b" / "profile.xml"));
  EXPECT_EQ(slurp(dir_ / "a" / "deployment.json"), slurp(dir_ / "b" / "deployment.json"));
}

TEST_F(InstallationFile, TemplateThatIsNotXmlIsRefused) {
  json j = tt_test::example_installation();
  std::ofstream(dir_ / "broken.xml") << "<dds><profiles>";
  j["profile_file"] = "broken.xml";
  const auto inst = tt::launch::load_installation(write(j));
  EXPECT_THROW((void)tt::launch::render_profile(inst, inst.host("rig")), std::invalid_argument);
}

TEST_F(InstallationFile, ServerProfileWithoutPrefixIsRefused) {
  json j = tt_test::example_installation();
  std::ofstream(dir_ / "noprefix.xml") << R"(<dds><profiles><participant profile_name="tt_ds_primary"><rtps><builtin>
      <discovery_config><discoveryServersList/></discovery_config><metatrafficUnicastLocatorList/></builtin></rtps>
      </participant></profiles></dds>)";
  j["profile_file"] = "noprefix.xml";
  const auto inst = tt::launch::load_installation(write(j));
  try {
    (void)tt::launch::render_profile(inst, inst.host("rig"));
    ADD_FAILURE() << "rendered";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tt_ds_primary has no rtps/prefix"), std::string::npos) << e.what();
  }
}

}  // namespace
