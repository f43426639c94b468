// tt::launch::load_deployment: what a deployment file must contain, and how a bad one is refused (with the
// field named). The oracle is the format in deploy/README.md and deploy/multihost/README.md.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tt/launch/deployment.hpp"

namespace {

namespace fs = std::filesystem;

class DeploymentFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tt-launch-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "profiles");
    std::ofstream(dir_ / "profiles" / "p.xml") << "<profiles/>\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes a deployment whose head (profile, domain) is valid, with BODY as the rest of the top-level object.
  fs::path write(const std::string& body) const {
    const fs::path file = dir_ / "deployment.json";
    std::ofstream(file) << R"({"name": "t", "profile_file": "profiles/p.xml", "profile": "tt_multihost",
                              "domain_id": 7)"
                        << (body.empty() ? "" : ", ") << body << "}\n";
    return file;
  }

  /// The message of the std::invalid_argument that loading FILE throws (fails the test if none is thrown).
  static std::string refusal(const fs::path& file) {
    try {
      (void)tt::launch::load_deployment(file);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    ADD_FAILURE() << file << " was accepted";
    return {};
  }

  fs::path dir_;
};

constexpr const char* kRig = R"("rig": {"backend": "twin", "processes": [{"name": "twin", "executable": "tt-twin"}]})";

TEST_F(DeploymentFile, HostWithoutRigIsAcceptedAndClaimsNoBackend) {
  const auto d = tt::launch::load_deployment(
      write(R"("processes": [{"name": "ik", "executable": "tt-ik", "args": ["--mode", "dynamic"]},
                             {"name": "planner", "executable": "tt-planner"}])"));
  EXPECT_FALSE(d.has_rig());
  EXPECT_TRUE(d.rig_backend.empty());
  ASSERT_EQ(d.processes.size(), 2U);
  EXPECT_EQ(d.processes[0].name, "ik");
  EXPECT_EQ(d.processes[0].args, (std::vector<std::string>{"--mode", "dynamic"}));
  EXPECT_EQ(d.processes[1].executable, "tt-planner");
  EXPECT_EQ(d.domain_id, 7);
}

TEST_F(DeploymentFile, RigProcessesStartBeforeTheOthers) {
  const auto d = tt::launch::load_deployment(write(std::string(R"("processes": [{"name": "ik"}], )") + kRig));
  EXPECT_TRUE(d.has_rig());
  EXPECT_EQ(d.rig_backend, "twin");
  ASSERT_EQ(d.processes.size(), 2U);
  EXPECT_EQ(d.processes[0].name, "twin");  // listed second in the file, started first
  EXPECT_EQ(d.processes[1].name, "ik");
  EXPECT_EQ(d.processes[1].executable, "ik");  // the name is the default executable
}

TEST_F(DeploymentFile, RigAloneIsADeployment) {
  const auto d = tt::launch::load_deployment(write(kRig));
  EXPECT_TRUE(d.has_rig());
  EXPECT_EQ(d.processes.size(), 1U);
}

TEST_F(DeploymentFile, NeitherRigNorProcessesIsRefused) {
  for (const char* body : {"", R"("processes": [])"}) {
    const std::string message = refusal(write(body));
    EXPECT_NE(message.find("rig, processes"), std::string::npos) << body << ": " << message;
    EXPECT_NE(message.find("start nothing"), std::string::npos) << body << ": " << message;
  }
}

TEST_F(DeploymentFile, AMalformedRigSectionIsRefusedEvenBesideProcesses) {
  const std::string processes = R"("processes": [{"name": "ik"}], )";
  struct Case {
    std::string rig;
    std::string field;
  };
  for (const Case& c : {Case{R"("rig": [])", "rig: must be an object"},
                        Case{R"("rig": {"processes": [{"name": "twin"}]})", "rig.backend: missing"},
                        Case{R"("rig": {"backend": "hardware", "processes": [{"name": "twin"}]})", "rig.backend"},
                        Case{R"("rig": {"backend": "twin", "processes": []})", "rig.processes: missing or empty"},
                        Case{R"("rig": {"backend": "twin", "processes": [{"executable": "tt-twin"}]})",
                             "rig.processes[0].name: missing"}}) {
    const std::string message = refusal(write(processes + c.rig));
    EXPECT_NE(message.find(c.field), std::string::npos) << c.rig << ": " << message;
  }
}

TEST_F(DeploymentFile, ProcessFieldsAreCheckedAndNamed) {
  struct Case {
    std::string processes;
    std::string field;
  };
  for (const Case& c : {Case{R"("processes": {"name": "ik"})", "processes: must be an array"},
                        Case{R"("processes": [{"name": "ik", "args": "--mode"}])", "processes[0].args"},
                        Case{R"("processes": [{"name": "ik", "args": [true]}])", "processes[0].args[0]"},
                        Case{R"("processes": [{"name": "ik", "env": {"A": 1}}])", "processes[0].env.A"},
                        Case{R"("processes": [{"name": "ik", "task": "yes"}])", "processes[0].task"},
                        Case{R"("processes": [{"name": "ik"}, {"name": "ik"}])", "\"ik\" is used twice"}}) {
    const std::string message = refusal(write(c.processes));
    EXPECT_NE(message.find(c.field), std::string::npos) << c.processes << ": " << message;
  }
}

TEST_F(DeploymentFile, PathsAreRelativeToTheFileAndMustExist) {
  const auto d = tt::launch::load_deployment(write(R"("processes": [{"name": "ik"}])"));
  EXPECT_TRUE(d.profile_file.is_absolute());
  EXPECT_TRUE(fs::equivalent(d.profile_file, dir_ / "profiles" / "p.xml"));

  const std::string message =
      refusal(write(R"("mechanism": "no-such-rig.json", "processes": [{"name": "ik"}])"));
  EXPECT_NE(message.find("mechanism"), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
}

TEST_F(DeploymentFile, HeadFieldsAreCheckedAndNamed) {
  const fs::path file = dir_ / "head.json";
  struct Case {
    std::string text;
    std::string field;
  };
  for (const Case& c :
       {Case{R"({"profile": "p", "domain_id": 1, "processes": [{"name": "ik"}]})", "profile_file: missing"},
        Case{R"({"profile_file": "profiles/p.xml", "profile": "p", "domain_id": 233, "processes": [{"name": "ik"}]})",
             "domain_id: must be in 0..232"},
        Case{R"({"profile_file": "profiles/p.xml", "profile": "p", "domain_id": 1, "time_base": "steady",
                 "processes": [{"name": "ik"}]})",
             "time_base"},
        Case{"[1, 2]", "(top level): must be an object"},
        Case{"{\"profile_file\": ", "not valid JSON"}}) {
    std::ofstream(file) << c.text;
    const std::string message = refusal(file);
    EXPECT_NE(message.find(c.field), std::string::npos) << c.text << ": " << message;
  }
  EXPECT_NE(refusal(dir_ / "absent.json").find("cannot be read"), std::string::npos);
}

TEST_F(DeploymentFile, StartDelayIsSecondsAfterThePreviousStartAndDefaultsToZero) {
  const auto d = tt::launch::load_deployment(
      write(R"("processes": [{"name": "rig"}, {"name": "ik", "start_delay_s": 1}, {"name": "planner", "start_delay_s": 0.25}])"));
  ASSERT_EQ(d.processes.size(), 3U);
  EXPECT_EQ(d.processes[0].start_delay_s, 0.0);
  EXPECT_DOUBLE_EQ(d.processes[1].start_delay_s, 1.0);
  EXPECT_DOUBLE_EQ(d.processes[2].start_delay_s, 0.25);
  EXPECT_FALSE(d.processes[1].redundant);  // not a deployment-file field
}

TEST_F(DeploymentFile, StartDelayMustBeANonNegativeNumberOfSeconds) {
  for (const char* delay : {"-0.5", "\"1\"", "true", "null", "3601"}) {
    const std::string message =
        refusal(write(std::string(R"("processes": [{"name": "ik"}, {"name": "planner", "start_delay_s": )") + delay + "}]"));
    EXPECT_NE(message.find("processes[1].start_delay_s: must be a number of seconds in 0..3600"), std::string::npos)
        << delay << ": " << message;
  }
}

}  // namespace
