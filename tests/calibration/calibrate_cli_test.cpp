// tt-calibrate on files it cannot use: each gives a message that says why and a nonzero exit (1 for a file that
// is not a recording of a rig, 4 for one with too little in it), never a crash. The recordings are written here
// with tt::mcap and the generated CDR types, as tt-record writes them.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "tt/mcap/mcap.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code{-1};
  bool signalled{false};
  std::string output;
};

CliRun run(const std::string& args) {
  CliRun r;
  const std::string command = std::string(TT_CALIBRATE) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) r.output += buffer;
  const int status = pclose(pipe);
  r.signalled = WIFSIGNALED(status);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path dir() {
  const fs::path d = fs::path(TT_TEST_OUTPUT_DIR) / "cli";
  fs::create_directories(d);
  return d;
}

template <class PubSubType>
std::vector<std::uint8_t> cdr(typename PubSubType::type& sample) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload{type.getSerializedSizeProvider(&sample)()};
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

// A recording with `states` RigStates (enabled) and as many commands, 1 ms apart.
fs::path recording(const std::string& name, int states) {
  const fs::path p = dir() / name;
  tt::mcap::Writer w(p, {});
  const auto s_state = w.add_schema("tt::RigState", "omgidl", "");
  const auto s_cmd = w.add_schema("tt::ActuatorCommand", "omgidl", "");
  const auto c_state = w.add_channel(s_state, "tt/rig/state", "cdr", {});
  const auto c_cmd = w.add_channel(s_cmd, "tt/ik/command", "cdr", {});
  for (int k = 1; k <= states; ++k) {
    tt::ActuatorCommand c;
    c.header().stamp_ns(k * 1'000'000LL);
    c.length_commanded({0.8, 0.8, 0.8});
    auto bytes = cdr<tt::ActuatorCommandPubSubType>(c);
    w.write(c_cmd, static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(k), bytes);
    tt::RigState s;
    s.header().stamp_ns(k * 1'000'000LL);
    s.mode(tt::RIG_MODE_ENABLED);
    s.length_measured({0.8, 0.8, 0.8});
    s.force_measured({80.0, 80.0, 80.0});
    bytes = cdr<tt::RigStatePubSubType>(s);
    w.write(c_state, static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(k), bytes);
  }
  w.close();
  return p;
}

TEST(CalibrateCli, AMissingFileIsAnError) {
  const CliRun r = run((dir() / "does-not-exist.mcap").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("does-not-exist.mcap"), std::string::npos) << r.output;
}

TEST(CalibrateCli, AnEmptyOrNonMcapFileIsAnError) {
  const fs::path empty = dir() / "empty.mcap";
  std::ofstream{empty}.close();
  CliRun r = run(empty.string());
  EXPECT_FALSE(r.signalled);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("empty.mcap"), std::string::npos) << r.output;
  const fs::path text = dir() / "text.mcap";
  std::ofstream{text} << "this is not an MCAP file\n";
  r = run(text.string());
  EXPECT_FALSE(r.signalled);
  EXPECT_EQ(r.exit_code, 1) << r.output;
}

TEST(CalibrateCli, AnMcapWithoutTheRigTopicsIsAnError) {
  const fs::path p = dir() / "no-channels.mcap";
  {
    tt::mcap::Writer w(p, {});
    w.close();
  }
  const CliRun r = run(p.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no tt/rig/state channel"), std::string::npos) << r.output;
}

TEST(CalibrateCli, ARecordingWithTooLittleInItIsNoDataWithAReport) {
  const fs::path p = recording("short.mcap", 5);
  const fs::path report = dir() / "short.calibration.json";
  fs::remove(report);
  const CliRun r = run(p.string() + " --report " + report.string());
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("no_data"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(report));
}

TEST(CalibrateCli, ATruncatedRecordingIsReadAsFarAsItIsIntact) {
  const fs::path whole = recording("whole.mcap", 400);
  std::ifstream in(whole, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const double fraction : {0.1, 0.5, 0.9}) {
    const fs::path cut = dir() / ("cut-" + std::to_string(static_cast<int>(fraction * 100)) + ".mcap");
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(static_cast<double>(bytes.size()) * fraction));
    const CliRun r = run(cut.string() + " --report -");
    EXPECT_FALSE(r.signalled) << r.output;
    EXPECT_NE(r.exit_code, 0) << r.output;  // at rest: nothing to identify, whatever survived the cut
    EXPECT_NE(r.exit_code, -1) << r.output;
  }
}

TEST(CalibrateCli, AnUnknownOptionIsAnError) {
  const CliRun r = run("x.mcap --frobnicate 3");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--frobnicate"), std::string::npos) << r.output;
}

}  // namespace
