// ttctl's DDS subcommands refuse a bad command line before touching DDS: exit 2 and a message naming the
// problem, at once. No network.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ttctl_process.hpp"

namespace {

using namespace std::chrono_literals;

tt::test::Run ttctl(std::vector<std::string> args) {
  args.insert(args.begin(), TTCTL_PATH);
  return tt::test::run_process(std::move(args), 10s);
}

void expect_usage_error(std::vector<std::string> args, const std::string& message) {
  const auto run = ttctl(args);
  std::string line;
  for (const auto& a : args) line += a + " ";
  EXPECT_EQ(run.exit_status, 2) << line << run.err;
  EXPECT_NE(run.err.find(message), std::string::npos) << line << "\n" << run.err;
  EXPECT_TRUE(run.out.empty()) << line << run.out;
  EXPECT_LT(run.elapsed, 2s) << line;  // no DDS wait happened
}

TEST(TtctlCli, BadCommandLinesExitTwoNamingTheProblem) {
  expect_usage_error({"goal", "circle", "--periods", "0"}, "--periods: '0' is not an integer >= 1");
  expect_usage_error({"goal", "circle", "--period", "-1"}, "--period: must be > 0");
  expect_usage_error({"goal", "circle", "--radii", "0.1"}, "--radii: expected 2 comma-separated numbers");
  expect_usage_error({"goal", "circle", "--height", "nan"}, "--height: 'nan' is not a finite number");
  expect_usage_error({"goal", "move-to", "1,2,x"}, "move-to target: 'x' is not a finite number");
  expect_usage_error({"goal", "move-to", "0,0,0.5", "--radii", "1,1"}, "unknown option '--radii'");
  expect_usage_error({"goal", "waypoints"}, "waypoints takes at least one");
  expect_usage_error({"goal", "waypoints", "0,0,0.5:-1"}, "duration: must be >= 0");
  expect_usage_error({"goal", "spiral"}, "unknown goal kind 'spiral'");
  expect_usage_error({"goal", "hold", "--timeout", "-2"}, "--timeout: must be >= 0");
  expect_usage_error({"goal", "hold", "--domain", "999"}, "--domain: '999' is not a DDS domain id");
  expect_usage_error({"cancel"}, "cancel takes one goal ID");
  expect_usage_error({"echo", "tt/rig/stat"}, "unknown topic 'tt/rig/stat'");
  expect_usage_error({"echo", "tt/rig/state", "--count", "0"}, "--count: '0' is not an integer >= 1");
  expect_usage_error({"rig", "launch"}, "unknown rig action 'launch'");
  expect_usage_error({"status", "extra"}, "status takes no positional argument");
}

TEST(TtctlCli, EverySubcommandHasHelpOnStdout) {
  for (const char* sub : {"goal", "cancel", "status", "echo", "rig"}) {
    const auto run = ttctl({sub, "--help"});
    EXPECT_EQ(run.exit_status, 0) << sub << run.err;
    EXPECT_NE(run.out.find(std::string{"usage: ttctl "} + sub), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("--timeout SECONDS"), std::string::npos) << sub;
    EXPECT_NE(run.out.find("--domain ID"), std::string::npos) << sub;
  }
}

TEST(TtctlCli, EchoListNamesEveryTopicOnePerLine) {
  const auto run = ttctl({"echo", "--list"});
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.out,
            "tt/rig/description\ntt/plan/goal\ntt/plan/goal_status\ntt/plan/setpoint\ntt/ik/command\n"
            "tt/ik/status\ntt/rig/state\ntt/rig/control\ntt/twin/truth\ntt/health\ntt/monitor/alarm\n");
}

}  // namespace
