// Bad command lines of tt-bridge and tt-rig-emulator: a clear error naming the option, exit status 1, before
// any network or DDS entity exists.
#include <gtest/gtest.h>

#include <chrono>

#include "child_process.hpp"

using namespace std::chrono_literals;

namespace {

struct Outcome {
  int status{-1};
  std::string output;
};

Outcome run(std::vector<std::string> args, const std::string& log) {
  tt::test::ChildProcess p(std::move(args), {}, std::string(TT_TEST_LOG_DIR) + "/" + log + ".log");
  const std::optional<int> status = p.wait(10s);
  return {status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1, p.output()};
}

}  // namespace

TEST(BridgeCli, BadOptionsAreRefusedNamingTheOption) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{TT_BRIDGE, "--controller", "no-port"}, "--controller: expected HOST:PORT"},
      {{TT_BRIDGE, "--controller", "h:99999"}, "bad port"},
      {{TT_BRIDGE, "--rate", "0"}, "--rate: must be > 0"},
      {{TT_BRIDGE, "--misses", "1.5"}, "--misses"},
      {{TT_BRIDGE, "--payload", "-1"}, "--payload"},
      {{TT_BRIDGE, "--bogus"}, "unknown option '--bogus'"},
      {{TT_BRIDGE, "--following-error", "-0.1"}, "--following-error: must be >= 0"},
      {{TT_BRIDGE, "--force-mismatch-moving", "nan"}, "--force-mismatch-moving"},
      {{TT_BRIDGE, "--round-trip-max", "0.05"}, "--round-trip-max: must be below --response-timeout"},
      {{TT_RIG_EMULATOR, "--fault", "melt@1"}, "fault 'melt@1': unknown kind"},
      {{TT_RIG_EMULATOR, "--fault", "break:5@1"}, "spring must be 0, 1 or 2"},
      {{TT_RIG_EMULATOR, "--port", "80"}, "--port"},
      {{TT_RIG_EMULATOR, "--start", "1,2"}, "--start"},
      {{TT_RIG_EMULATOR, "--start", "0,0,5"}, "outside the stroke"},
      {{TT_RIG_EMULATOR, "--faults", "/nonexistent/faults.txt"}, "cannot read fault file"},
  };
  int n = 0;
  for (const auto& [args, text] : cases) {
    const Outcome o = run(args, "cli-" + std::to_string(n++));
    EXPECT_EQ(o.status, 1) << args.back() << ": " << o.output;
    EXPECT_NE(o.output.find(text), std::string::npos) << args.back() << ": " << o.output;
  }
}

TEST(BridgeCli, HelpExitsZero) {
  EXPECT_EQ(run({TT_BRIDGE, "--help"}, "cli-help-bridge").status, 0);
  EXPECT_EQ(run({TT_RIG_EMULATOR, "--help"}, "cli-help-emulator").status, 0);
}
