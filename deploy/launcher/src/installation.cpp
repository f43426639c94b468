#include "tt/launch/installation.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "json_fields.hpp"

namespace tt::launch {
namespace {

using nlohmann::json;
using detail::fail;
using detail::required_string;

constexpr std::array<const char*, kMaxDiscoveryServers> kServerProfiles{"tt_ds_primary", "tt_ds_backup"};
// fast-discovery-server is what `fastdds discovery` runs as a child: running it directly, the launcher's
// SIGTERM reaches the server itself and its exit status is the server's.
constexpr const char* kDiscoveryServerExecutable = "fast-discovery-server";

int required_int(const std::filesystem::path& file, const json& object, const std::string& key,
                 const std::string& where) {
  if (!object.contains(key)) fail(file, where + key, "missing");
  if (!object[key].is_number_integer()) fail(file, where + key, "must be an integer");
  return object[key].get<int>();
}

const json& required_array(const std::filesystem::path& file, const json& object, const std::string& key,
                           const std::string& where) {
  if (!object.contains(key)) fail(file, where + key, "missing");
  if (!object[key].is_array() || object[key].empty()) fail(file, where + key, "must be a non-empty array");
  return object[key];
}

std::string optional_string(const std::filesystem::path& file, const json& object, const std::string& key,
                            const std::string& where, const std::string& fallback) {
  return object.contains(key) ? required_string(file, object, key, where) : fallback;
}

bool is_ipv4(const std::string& text) {
  int parts = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = std::min(text.find('.', start), text.size());
    const std::string part = text.substr(start, end - start);
    if (part.empty() || part.size() > 3 || !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return false;
    if (std::stoi(part) > 255) return false;
    ++parts;
    if (end == text.size()) break;
    start = end + 1;
  }
  return parts == 4;
}

std::string check_ipv4(const std::filesystem::path& file, const json& value, const std::string& where) {
  const std::string text = value.is_string() ? value.get<std::string>() : std::string();
  if (!is_ipv4(text)) fail(file, where, "'" + text + "' is not an IPv4 address");
  return text;
}

InstallationProcess parse_installation_process(const std::filesystem::path& file, const json& j, const std::string& where) {
  InstallationProcess p;
  p.spec = detail::parse_process(file, j, where);
  if (j.contains("rig")) {
    if (!j["rig"].is_boolean()) fail(file, where + ".rig", "must be true or false");
    p.rig = j["rig"].get<bool>();
  }
  if (j.contains("profile")) p.profile = required_string(file, j, "profile", where + ".");
  return p;
}

// --- profile rendering ---------------------------------------------------------------------------------------

void remove_element_children(tinyxml2::XMLElement* parent) {
  // Comments stay: they explain the template's values, and the rendered copy is read by people too.
  tinyxml2::XMLNode* child = parent->FirstChild();
  while (child != nullptr) {
    tinyxml2::XMLNode* next = child->NextSibling();
    if (child->ToComment() == nullptr) parent->DeleteChild(child);
    child = next;
  }
}

tinyxml2::XMLElement* add_text_element(tinyxml2::XMLElement* parent, const char* name, const std::string& text) {
  tinyxml2::XMLElement* e = parent->InsertNewChildElement(name);
  e->SetText(text.c_str());
  return e;
}

void add_locator(tinyxml2::XMLElement* list, const std::string& address, const int* port) {
  tinyxml2::XMLElement* udp = list->InsertNewChildElement("locator")->InsertNewChildElement("udpv4");
  add_text_element(udp, "address", address);
  if (port != nullptr) add_text_element(udp, "port", std::to_string(*port));
}

void add_remote_server(tinyxml2::XMLElement* list, const DiscoveryServer& server) {
  tinyxml2::XMLElement* rs = list->InsertNewChildElement("RemoteServer");
  rs->SetAttribute("prefix", server.guid_prefix().c_str());
  add_locator(rs->InsertNewChildElement("metatrafficUnicastLocatorList"), server.address, &server.port);
}

tinyxml2::XMLElement* child_path(tinyxml2::XMLElement* e, std::initializer_list<const char*> path) {
  for (const char* name : path) {
    if (e == nullptr) return nullptr;
    e = e->FirstChildElement(name);
  }
  return e;
}

// Two spaces per level, as the templates in deploy/profiles are written (tinyxml2 prints four).
class ProfilePrinter : public tinyxml2::XMLPrinter {
 protected:
  void PrintSpace(int depth) override {
    for (int i = 0; i < depth; ++i) Write("  ");
  }
};

template <typename F>
void for_each_element(tinyxml2::XMLElement* root, const char* name, F&& f) {
  for (tinyxml2::XMLElement* e = root->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    if (std::string_view(e->Name()) == name) f(e);
    else for_each_element(e, name, f);
  }
}

}  // namespace

std::string DiscoveryServer::profile() const { return kServerProfiles.at(index); }

std::string DiscoveryServer::guid_prefix() const {
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "44.53.%02x.5f.45.50.52.4f.53.49.4d.41", static_cast<unsigned>(index));
  return prefix;
}

bool InstallationHost::has_rig() const {
  return std::any_of(processes.begin(), processes.end(), [](const InstallationProcess& p) { return p.rig; });
}

const InstallationHost& Installation::host(const std::string& host_name) const {
  for (const InstallationHost& h : hosts)
    if (h.name == host_name) return h;
  std::string names;
  for (const std::string& n : host_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument(file.string() + ": no host named \"" + host_name + "\" (hosts: " + names + ")");
}

std::vector<std::string> Installation::host_names() const {
  std::vector<std::string> names;
  for (const InstallationHost& h : hosts) names.push_back(h.name);
  return names;
}

std::vector<DiscoveryServer> Installation::servers_on(const InstallationHost& h) const {
  std::vector<DiscoveryServer> on;
  for (const DiscoveryServer& s : discovery_servers)
    if (s.host == h.name) on.push_back(s);
  return on;
}

Installation load_installation(const std::filesystem::path& path) {
  const std::filesystem::path file = std::filesystem::absolute(path);
  const json j = detail::read_json_object(path);
  Installation inst;
  inst.file = file;
  inst.name = optional_string(path, j, "name", "", inst.name);
  inst.profile_file = detail::relative_to(file, required_string(path, j, "profile_file", ""));
  if (!std::filesystem::is_regular_file(inst.profile_file))
    fail(path, "profile_file", inst.profile_file.string() + " does not exist");
  inst.profile = optional_string(path, j, "profile", "", inst.profile);
  inst.domain_id = required_int(path, j, "domain_id", "");
  if (inst.domain_id < 0 || inst.domain_id > 232) fail(path, "domain_id", "must be in 0..232");
  inst.time_base = optional_string(path, j, "time_base", "", inst.time_base);
  if (inst.time_base != "wall" && inst.time_base != "sim") fail(path, "time_base", "must be \"wall\" or \"sim\"");
  inst.rig_backend = optional_string(path, j, "rig_backend", "", inst.rig_backend);
  if (inst.rig_backend != "twin" && inst.rig_backend != "bridge")
    fail(path, "rig_backend", "must be \"twin\" or \"bridge\"");
  if (j.contains("mechanism")) {
    inst.mechanism_file = detail::relative_to(file, required_string(path, j, "mechanism", ""));
    if (!std::filesystem::is_regular_file(inst.mechanism_file))
      fail(path, "mechanism", inst.mechanism_file.string() + " does not exist");
  }

  const json& hosts = required_array(path, j, "hosts", "");
  std::set<std::string> host_names;
  for (std::size_t i = 0; i < hosts.size(); ++i) {
    const std::string w = "hosts[" + std::to_string(i) + "]";
    const json& h = hosts[i];
    if (!h.is_object()) fail(path, w, "must be an object");
    InstallationHost host;
    host.name = required_string(path, h, "name", w + ".");
    if (!host_names.insert(host.name).second) fail(path, w + ".name", "\"" + host.name + "\" is used twice");
    const json& addresses = required_array(path, h, "addresses", w + ".");
    for (std::size_t a = 0; a < addresses.size(); ++a)
      host.addresses.push_back(check_ipv4(path, addresses[a], w + ".addresses[" + std::to_string(a) + "]"));
    if (h.contains("processes")) {
      if (!h["processes"].is_array()) fail(path, w + ".processes", "must be an array");
      std::set<std::string> process_names;
      for (std::size_t p = 0; p < h["processes"].size(); ++p) {
        const std::string wp = w + ".processes[" + std::to_string(p) + "]";
        host.processes.push_back(parse_installation_process(path, h["processes"][p], wp));
        if (!process_names.insert(host.processes.back().spec.name).second)
          fail(path, wp + ".name", "\"" + host.processes.back().spec.name + "\" is used twice on this host");
      }
    }
    inst.hosts.push_back(std::move(host));
  }

  const json& servers = required_array(path, j, "discovery_servers", "");
  if (servers.size() > kMaxDiscoveryServers)
    fail(path, "discovery_servers", "at most " + std::to_string(kMaxDiscoveryServers) + " (primary, backup)");
  for (std::size_t i = 0; i < servers.size(); ++i) {
    const std::string w = "discovery_servers[" + std::to_string(i) + "]";
    const json& s = servers[i];
    if (!s.is_object()) fail(path, w, "must be an object");
    DiscoveryServer server;
    server.index = i;
    server.name = optional_string(path, s, "name", w + ".", i == 0 ? "primary" : "backup");
    server.host = required_string(path, s, "host", w + ".");
    const auto host_it = std::find_if(inst.hosts.begin(), inst.hosts.end(),
                                      [&](const InstallationHost& h) { return h.name == server.host; });
    if (host_it == inst.hosts.end()) fail(path, w + ".host", "no host named \"" + server.host + "\"");
    if (!s.contains("address")) fail(path, w + ".address", "missing");
    server.address = check_ipv4(path, s["address"], w + ".address");
    if (std::find(host_it->addresses.begin(), host_it->addresses.end(), server.address) == host_it->addresses.end())
      fail(path, w + ".address", server.address + " is not one of host \"" + server.host + "\"'s addresses");
    if (s.contains("port")) {
      if (!s["port"].is_number_integer() || s["port"].get<long long>() < 1 || s["port"].get<long long>() > 65535)
        fail(path, w + ".port", "must be in 1..65535");
      server.port = s["port"].get<int>();
    }
    for (const DiscoveryServer& other : inst.discovery_servers) {
      if (other.name == server.name) fail(path, w + ".name", "\"" + server.name + "\" is used twice");
      // Fast DDS binds a server's UDP port on every whitelisted address of its host, whatever address the
      // locator names: a second server on the same host and port fails to start ("wasn't able to allocate
      // the specified listening port"), even on another address of that host.
      if (other.host == server.host && other.port == server.port)
        fail(path, w + ".port", std::to_string(server.port) + " is also discovery_servers[" +
                                    std::to_string(other.index) + "]'s on host \"" + server.host +
                                    "\"; two servers on one host need different ports");
    }
    // The server runs beside the host's processes under the name discovery-NAME.
    for (const InstallationProcess& p : host_it->processes)
      if (p.spec.name == "discovery-" + server.name)
        fail(path, w + ".name", "the process name \"discovery-" + server.name + "\" is taken on host \"" +
                                    server.host + "\"");
    inst.discovery_servers.push_back(std::move(server));
  }

  const auto rig_hosts = std::count_if(inst.hosts.begin(), inst.hosts.end(),
                                       [](const InstallationHost& h) { return h.has_rig(); });
  if (rig_hosts != 1) fail(path, "hosts", "exactly one host must carry the rig's processes (\"rig\": true)");
  return inst;
}

std::string render_profile(const Installation& inst, const InstallationHost& host) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(inst.profile_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw std::invalid_argument(inst.profile_file.string() + ": not valid XML: " + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) throw std::invalid_argument(inst.profile_file.string() + ": no root element");
  const auto missing = [&](const std::string& profile, const std::string& what) {
    return std::invalid_argument(inst.profile_file.string() + ": participant profile " + profile + " has no " + what);
  };

  for_each_element(root, "interfaceWhiteList", [&](tinyxml2::XMLElement* whitelist) {
    remove_element_children(whitelist);
    for (const std::string& a : host.addresses) add_text_element(whitelist, "address", a);
  });
  for_each_element(root, "participant", [&](tinyxml2::XMLElement* participant) {
    const char* attribute = participant->Attribute("profile_name");
    const std::string name = attribute != nullptr ? attribute : "";
    tinyxml2::XMLElement* builtin = child_path(participant, {"rtps", "builtin"});
    if (builtin == nullptr) return;
    tinyxml2::XMLElement* own = builtin->FirstChildElement("metatrafficUnicastLocatorList");
    tinyxml2::XMLElement* servers_list = child_path(builtin, {"discovery_config", "discoveryServersList"});
    const auto role = std::find(kServerProfiles.begin(), kServerProfiles.end(), name);
    if (role != kServerProfiles.end()) {
      const auto index = static_cast<std::size_t>(role - kServerProfiles.begin());
      if (index >= inst.discovery_servers.size()) return;  // a backup profile the installation does not use
      const DiscoveryServer& me = inst.discovery_servers[index];
      tinyxml2::XMLElement* prefix = child_path(participant, {"rtps", "prefix"});
      if (prefix == nullptr) throw missing(name, "rtps/prefix");
      if (own == nullptr) throw missing(name, "rtps/builtin/metatrafficUnicastLocatorList");
      if (servers_list == nullptr) throw missing(name, "rtps/builtin/discovery_config/discoveryServersList");
      prefix->SetText(me.guid_prefix().c_str());
      remove_element_children(own);
      add_locator(own, me.address, &me.port);
      remove_element_children(servers_list);
      for (const DiscoveryServer& other : inst.discovery_servers)
        if (other.index != index) add_remote_server(servers_list, other);
      // A lone server has no peer, and Fast DDS refuses the whole file over an empty list ("getXMLList
      // couldn't find any RemoteServer"): leave the element out.
      if (servers_list->FirstChildElement() == nullptr) servers_list->Parent()->DeleteChild(servers_list);
    } else if (servers_list != nullptr) {
      remove_element_children(servers_list);
      for (const DiscoveryServer& s : inst.discovery_servers) add_remote_server(servers_list, s);
      if (own != nullptr) {
        remove_element_children(own);
        add_locator(own, host.addresses.front(), nullptr);  // port: the domain's standard RTPS port
      }
    }
  });

  ProfilePrinter printer;
  root->Accept(&printer);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- Rendered by tt-launch for host \"" + host.name + "\" of " +
         inst.file.filename().string() + " from " + inst.profile_file.filename().string() +
         "; edit the installation file and render again instead of editing this copy. -->\n" + printer.CStr();
}

Deployment host_deployment(const Installation& inst, const InstallationHost& host,
                           const std::filesystem::path& profile_file) {
  Deployment d;
  d.name = inst.name + "-" + host.name;
  d.profile_file = profile_file;
  d.profile = inst.profile;
  d.domain_id = inst.domain_id;
  d.time_base = inst.time_base;
  d.mechanism_file = inst.mechanism_file;
  if (host.has_rig()) d.rig_backend = inst.rig_backend;
  // The servers first: the clients then find them listening (they would retry every 250 ms otherwise).
  for (const DiscoveryServer& s : inst.servers_on(host)) {
    ProcessSpec server;
    server.name = "discovery-" + s.name;
    server.executable = kDiscoveryServerExecutable;
    server.args = {"-x", s.profile() + "@" + profile_file.string()};
    server.redundant = inst.discovery_servers.size() > 1;
    d.processes.push_back(std::move(server));
  }
  const auto add = [&](const InstallationProcess& p) {
    ProcessSpec spec = p.spec;
    if (!p.profile.empty()) spec.env["TT_DDS_PROFILE"] = p.profile;
    d.processes.push_back(std::move(spec));
  };
  for (const InstallationProcess& p : host.processes)
    if (p.rig) add(p);
  for (const InstallationProcess& p : host.processes)
    if (!p.rig) add(p);
  return d;
}

std::vector<std::pair<std::string, std::string>> host_environment(const Installation& inst,
                                                                  const std::filesystem::path& profile_file,
                                                                  const std::filesystem::path& mechanism_file) {
  std::vector<std::pair<std::string, std::string>> env{
      {"FASTRTPS_DEFAULT_PROFILES_FILE", profile_file.string()},
      {"TT_DDS_PROFILE_FILE", profile_file.string()},
      {"TT_DDS_PROFILE", inst.profile},
      {"TT_DOMAIN_ID", std::to_string(inst.domain_id)},
      {"TT_TIME_BASE", inst.time_base},
      {"TT_RIG_BACKEND", inst.rig_backend},
  };
  if (!mechanism_file.empty()) env.emplace_back("TT_MECHANISM_FILE", mechanism_file.string());
  return env;
}

namespace {

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

nlohmann::ordered_json process_json(const InstallationProcess& p) {
  nlohmann::ordered_json entry = nlohmann::ordered_json::object();
  entry["name"] = p.spec.name;
  entry["executable"] = p.spec.executable;
  if (!p.spec.args.empty()) entry["args"] = p.spec.args;
  if (p.spec.task) entry["task"] = true;
  if (p.spec.start_delay_s > 0.0) entry["start_delay_s"] = p.spec.start_delay_s;
  std::map<std::string, std::string> env = p.spec.env;
  if (!p.profile.empty()) env["TT_DDS_PROFILE"] = p.profile;
  if (!env.empty()) entry["env"] = env;
  return entry;
}

}  // namespace

void render_host(const Installation& inst, const InstallationHost& host, const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path dir = std::filesystem::absolute(out_dir);
  const std::filesystem::path profile = dir / "profile.xml";
  write_file(profile, render_profile(inst, host));
  std::filesystem::path mechanism;
  if (!inst.mechanism_file.empty()) {
    mechanism = dir / "mechanism.json";
    std::filesystem::copy_file(inst.mechanism_file, mechanism, std::filesystem::copy_options::overwrite_existing);
  }

  // nlohmann's ordered_json keeps the keys in the order a reader expects (head, rig, processes).
  nlohmann::ordered_json deployment;
  deployment["name"] = inst.name + "-" + host.name;
  std::string addresses;
  for (const std::string& a : host.addresses) addresses += (addresses.empty() ? "" : ", ") + a;
  deployment["description"] = "The processes of host \"" + host.name + "\" (" + addresses + "), rendered from " +
                              inst.file.filename().string() + ".";
  deployment["profile_file"] = "profile.xml";
  deployment["profile"] = inst.profile;
  deployment["domain_id"] = inst.domain_id;
  deployment["time_base"] = inst.time_base;
  if (!mechanism.empty()) deployment["mechanism"] = "mechanism.json";
  nlohmann::ordered_json rig = nlohmann::ordered_json::array(), others = nlohmann::ordered_json::array();
  for (const InstallationProcess& p : host.processes) (p.rig ? rig : others).push_back(process_json(p));
  if (!rig.empty()) {
    deployment["rig"]["backend"] = inst.rig_backend;
    deployment["rig"]["processes"] = rig;
  }
  deployment["processes"] = others;
  // A host that only carries discovery servers has nothing for a plain deployment (tt-launch refuses an empty
  // one); its servers run from discovery-NAME.sh, or all of it with tt-launch --host.
  const std::filesystem::path deployment_file = dir / "deployment.json";
  if (!host.processes.empty()) write_file(deployment_file, deployment.dump(2) + "\n");
  else std::filesystem::remove(deployment_file);

  std::string env_text;
  for (const auto& [key, value] : host_environment(inst, profile, mechanism)) env_text += key + "=" + value + "\n";
  write_file(dir / "dds.env", env_text);

  for (const DiscoveryServer& s : inst.servers_on(host)) {
    const std::filesystem::path script = dir / ("discovery-" + s.name + ".sh");
    write_file(script, "#!/bin/sh\n# Discovery server " + std::to_string(s.index) + " of " + inst.name +
                           ", listening on " + s.address + ":" + std::to_string(s.port) + ".\n"
                           "cd \"$(dirname \"$0\")\" && exec fastdds discovery -x \"" + s.profile() +
                           "@$PWD/profile.xml\"\n");
    std::filesystem::permissions(script, std::filesystem::perms::owner_all | std::filesystem::perms::group_read |
                                             std::filesystem::perms::group_exec | std::filesystem::perms::others_read |
                                             std::filesystem::perms::others_exec);
  }
}

}  // namespace tt::launch
