// tt::dds pieces that need no network: option parsing, the clock, the wait loop's timing and stop.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>

#include "tt/dds/clock.hpp"
#include "tt/dds/options.hpp"
#include "tt/dds/wait_loop.hpp"

namespace {

using namespace std::chrono_literals;

TEST(DdsOptions, CommandLineOptionsAreConsumedAndTheRestKept) {
  ::unsetenv("TT_DDS_PROFILE_FILE");
  ::unsetenv("TT_DDS_PROFILE");
  ::unsetenv("TT_DOMAIN_ID");
  std::vector<std::string> args{"--rate", "500", "--profile-file", "/x/local.xml", "--domain=42", "--profile", "p",
                                "goal.json"};
  const auto options = tt::dds::parse_dds_options(args);
  EXPECT_EQ(options.profile_file, "/x/local.xml");
  EXPECT_EQ(options.profile, "p");
  EXPECT_EQ(options.domain_id, 42);
  EXPECT_EQ(args, (std::vector<std::string>{"--rate", "500", "goal.json"}));
}

TEST(DdsOptions, EnvironmentIsTheDefaultAndTheCommandLineWins) {
  ::setenv("TT_DOMAIN_ID", "7", 1);
  ::setenv("TT_DDS_PROFILE", "tt_multihost", 1);
  std::vector<std::string> none;
  EXPECT_EQ(tt::dds::parse_dds_options(none).domain_id, 7);
  EXPECT_EQ(tt::dds::parse_dds_options(none).profile, "tt_multihost");
  std::vector<std::string> args{"--domain", "9"};
  EXPECT_EQ(tt::dds::parse_dds_options(args).domain_id, 9);
  ::unsetenv("TT_DOMAIN_ID");
  ::unsetenv("TT_DDS_PROFILE");
}

TEST(DdsOptions, MalformedDomainIdsAreRejected) {
  for (const char* bad : {"", "-1", "233", "4x", "1e3", " 4"}) {
    std::vector<std::string> args{"--domain", bad};
    EXPECT_THROW((void)tt::dds::parse_dds_options(args), std::invalid_argument) << "'" << bad << "'";
  }
  std::vector<std::string> missing{"--domain"};
  EXPECT_THROW((void)tt::dds::parse_dds_options(missing), std::invalid_argument);
  ::setenv("TT_DOMAIN_ID", "many", 1);
  EXPECT_THROW((void)tt::dds::dds_options_from_env(), std::invalid_argument);
  ::unsetenv("TT_DOMAIN_ID");
}

TEST(DdsOptions, DefaultProfileFileIsTheLocalProfileOfTheCheckout) {
  EXPECT_EQ(tt::dds::default_profile_file().filename(), "local.xml");
  EXPECT_TRUE(std::filesystem::exists(tt::dds::default_profile_file()));
}

TEST(SimClock, NeverRunsBackwards) {
  tt::dds::Clock clock{tt::dds::TimeBase::sim};
  EXPECT_EQ(clock.now_ns(), 0);
  EXPECT_TRUE(clock.set_sim_ns(1'000));
  EXPECT_FALSE(clock.set_sim_ns(999));
  EXPECT_EQ(clock.now_ns(), 1'000);
  EXPECT_THROW((void)tt::dds::parse_time_base("simulated"), std::invalid_argument);
}

TEST(TimeBase, TheOptionWinsOverTheEnvironmentWhichWinsOverWall) {
  ::unsetenv("TT_TIME_BASE");
  EXPECT_EQ(tt::dds::time_base_from(std::nullopt), tt::dds::TimeBase::wall);
  ::setenv("TT_TIME_BASE", "sim", 1);
  EXPECT_EQ(tt::dds::time_base_from(std::nullopt), tt::dds::TimeBase::sim);
  EXPECT_EQ(tt::dds::time_base_from("wall"), tt::dds::TimeBase::wall);
  ::setenv("TT_TIME_BASE", "simulated", 1);
  try {
    (void)tt::dds::time_base_from(std::nullopt);
    ADD_FAILURE() << "a bad $TT_TIME_BASE was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("$TT_TIME_BASE"), std::string::npos) << e.what();
  }
  EXPECT_EQ(tt::dds::time_base_from("sim"), tt::dds::TimeBase::sim) << "the option does not read the environment";
  ::unsetenv("TT_TIME_BASE");
}

TEST(WallClock, FollowsTheSystemClock) {
  tt::dds::Clock clock{tt::dds::TimeBase::wall};
  const auto before = tt::dds::wall_now_ns();
  const auto now = clock.now_ns();
  EXPECT_GE(now, before);
  EXPECT_LT(now - before, 1'000'000'000);
  EXPECT_FALSE(clock.set_sim_ns(5));
}

// Oracle: the wall clock read around the conversion of "now" on the steady clock brackets it, and a steady
// instant later by d converts to a wall instant later by d (both within what two clock reads take).
TEST(WallClock, ASteadyInstantConvertsToTheWallInstantItWas) {
  const auto wall_before = tt::dds::wall_now_ns();
  const auto converted = tt::dds::wall_ns_of_steady(tt::dds::steady_now_ns());
  const auto wall_after = tt::dds::wall_now_ns();
  EXPECT_GE(converted, wall_before);
  EXPECT_LE(converted, wall_after);
  const std::int64_t steady = tt::dds::steady_now_ns();
  const std::int64_t d = 250'000'000;
  EXPECT_NEAR(static_cast<double>(tt::dds::wall_ns_of_steady(steady + d) - tt::dds::wall_ns_of_steady(steady)),
              static_cast<double>(d), 1e6);
}

TEST(WaitLoop, PeriodicTaskKeepsItsRate) {
  tt::dds::WaitLoop loop;
  int ticks = 0;
  loop.every(10ms, [&] { ++ticks; });
  const auto start = std::chrono::steady_clock::now();
  loop.run_until([] { return false; }, 505ms);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_GE(elapsed, 500ms);
  // 50 ticks on the grid; a loaded CI machine may skip a few, never add any.
  EXPECT_LE(ticks, 50);
  EXPECT_GE(ticks + static_cast<int>(loop.overruns()), 45);
}

TEST(WaitLoop, StopFromAnotherThreadEndsRunPromptly) {
  tt::dds::WaitLoop loop;
  std::thread stopper{[&] {
    std::this_thread::sleep_for(50ms);
    loop.stop();
  }};
  const auto start = std::chrono::steady_clock::now();
  loop.run();
  const auto elapsed = std::chrono::steady_clock::now() - start;
  stopper.join();
  EXPECT_LT(elapsed, 400ms);  // the idle wake is 500 ms: the guard condition, not a timeout, ended it
  EXPECT_TRUE(loop.stopped());
}

TEST(WaitLoop, StopFromACallbackEndsRunAfterIt) {
  tt::dds::WaitLoop loop;
  int ticks = 0;
  loop.every(1ms, [&] {
    if (++ticks == 3) loop.stop();
  });
  loop.run();
  EXPECT_EQ(ticks, 3);
}

TEST(WaitLoop, NonPositivePeriodIsRejected) {
  tt::dds::WaitLoop loop;
  EXPECT_THROW(loop.every(0ms, [] {}), std::invalid_argument);
}

}  // namespace
