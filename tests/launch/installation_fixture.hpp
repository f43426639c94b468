#pragma once
// A small installation file written per test: the example's shape (rig, control, operator station; primary
// and backup servers on two hosts) with the real multihost profile template, so the tests render what the
// installations render.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tt/launch/installation.hpp"

namespace tt_test {

namespace fs = std::filesystem;

inline nlohmann::json example_installation() {
  return nlohmann::json::parse(std::string(R"({
    "name": "lab",
    "profile_file": ")") + TT_SOURCE_DIR + R"(/deploy/profiles/multihost.xml",
    "domain_id": 150,
    "time_base": "sim",
    "mechanism": ")" + TT_SOURCE_DIR + R"(/deploy/mechanism/paper_rig.json",
    "rig_backend": "bridge",
    "discovery_servers": [
      {"name": "primary", "host": "ops", "address": "10.9.0.30", "port": 11811},
      {"name": "backup", "host": "ctl", "address": "10.9.0.21", "port": 11899}
    ],
    "hosts": [
      {"name": "rig", "addresses": ["10.9.0.10"],
       "processes": [{"name": "bridge", "executable": "tt-bridge", "rig": true, "args": ["--controller", "10.9.1.2:502"]}]},
      {"name": "ctl", "addresses": ["10.9.0.20", "10.9.0.21"],
       "processes": [{"name": "ik", "executable": "tt-ik", "args": ["--mode", "dynamic"]},
                     {"name": "planner", "executable": "tt-planner", "start_delay_s": 1.5}]},
      {"name": "ops", "addresses": ["10.9.0.30"],
       "processes": [{"name": "record", "executable": "tt-record", "profile": "tt_multihost_super"}]},
      {"name": "spare", "addresses": ["10.9.0.40"]}
    ]
  })");
}

class InstallationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tt-installation-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const nlohmann::json& j) const { return write_text(j.dump(2)); }
  fs::path write_text(const std::string& text) const {
    const fs::path file = dir_ / "hosts.json";
    std::ofstream(file) << text;
    return file;
  }

  /// The message of the std::invalid_argument that loading FILE throws (fails the test if none is thrown).
  static std::string refusal(const fs::path& file) {
    try {
      (void)tt::launch::load_installation(file);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    ADD_FAILURE() << file << " was accepted";
    return {};
  }

  fs::path dir_;
};

}  // namespace tt_test
