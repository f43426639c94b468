// DDS integration tests between real processes over the `local` profile, each in a domain of its own.
// Every wait is bounded; a child still running at the end of a test is killed.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include "exit_status.hpp"
#include "spawn.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/topics.hpp"


namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// A child process whose stdout we read line by line.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    try {
      pid_ = tt::test::spawn_process(args, {}, {.stdout_fd = fds[1]});  // stderr: the test's
    } catch (...) {
      ::close(fds[0]);
      ::close(fds[1]);
      throw;
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    tt::test::signal_group(pid_, SIGKILL);
    if (!status_) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    tt::test::forget_process(pid_);
    ::close(out_);
  }

  // The next line of stdout, or nullopt on timeout or end of output.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd pfd{out_, POLLIN, 0};
      if (::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[512];
      const auto n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // Every remaining line until end of output (bounded).
  std::string read_all(std::chrono::milliseconds timeout) {
    std::string all;
    const auto deadline = Clock::now() + timeout;
    while (auto line = read_line(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()))) {
      all += *line + "\n";
    }
    return all;
  }

  // The raw wait status once the child has exited, or nullopt if it is still running after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (!status_) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = status;
      } else if (Clock::now() >= deadline) {
        return std::nullopt;
      } else {
        std::this_thread::sleep_for(10ms);
      }
    }
    return status_;
  }

  void signal(int signal_number) const { ::kill(pid_, signal_number); }

 private:
  pid_t pid_{-1};
  int out_{-1};
  std::string buffer_;
  std::optional<int> status_;
};

std::vector<std::string> peer(const std::string& role, int domain, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{TT_DDS_TEST_PEER, role, "--profile-file", TT_LOCAL_PROFILE,
                                "--profile",      "tt_local", "--domain", std::to_string(domain)};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

using tt::test::exited_with;

// The only topic count the receiver reports on success: every topic of DESIGN.md §2.
constexpr int kTopicCount = 10;

TEST(DdsExchange, EveryTopicTypeArrivesIntactInAnotherProcess) {
  constexpr int kDomain = 41;
  Child receiver{peer("receive", kDomain, {"--timeout", "20"})};
  Child sender{peer("send", kDomain, {"--timeout", "20"})};
  const auto receiver_status = receiver.wait(30s);
  const std::string report = receiver.read_all(2s);
  EXPECT_TRUE(exited_with(receiver_status, 0)) << report;
  int ok_lines = 0;
  for (std::size_t pos = 0; (pos = report.find("ok tt/", pos)) != std::string::npos; ++pos) ++ok_lines;
  EXPECT_EQ(ok_lines, kTopicCount) << report;
  EXPECT_TRUE(exited_with(sender.wait(30s), 0));
}

TEST(DdsExchange, LateJoinerReceivesTheRigDescription) {
  // Transient local, keep last 1: a reader that starts after the description was written still gets it.
  constexpr int kDomain = 42;
  Child sender{peer("describe", kDomain, {"--timeout", "20"})};
  ASSERT_EQ(sender.read_line(20s), std::optional<std::string>{"written"});
  std::this_thread::sleep_for(500ms);  // let the sample sit in the writer's history, with nobody matched
  Child receiver{peer("receive", kDomain, {"--only", "tt/rig/description", "--timeout", "20"})};
  const auto receiver_status = receiver.wait(30s);
  const std::string report = receiver.read_all(2s);
  EXPECT_TRUE(exited_with(receiver_status, 0)) << report;
  EXPECT_NE(report.find("ok tt/rig/description"), std::string::npos) << report;
  EXPECT_TRUE(exited_with(sender.wait(30s), 0));
}

TEST(DdsExchange, ReceiverTimesOutWithoutASender) {
  // The bounded wait itself: nobody writes, so the receiver must give up (status 3), not hang.
  constexpr int kDomain = 43;
  Child receiver{peer("receive", kDomain, {"--timeout", "1"})};
  EXPECT_TRUE(exited_with(receiver.wait(15s), 3));
}

void expect_clean_stop_on(int signal_number, int domain) {
  Child idle{peer("idle", domain)};
  ASSERT_EQ(idle.read_line(20s), std::optional<std::string>{"ready"});
  std::this_thread::sleep_for(200ms);  // inside its wait loop by now
  const auto sent = Clock::now();
  idle.signal(signal_number);
  const auto status = idle.wait(5s);
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - sent);
  EXPECT_TRUE(exited_with(status, 0));
  EXPECT_LT(took.count(), 2000) << "took " << took.count() << " ms to stop";
}

TEST(DdsShutdown, SigtermStopsAProcessCleanlyAndPromptly) { expect_clean_stop_on(SIGTERM, 44); }

TEST(DdsShutdown, SigintStopsAProcessCleanlyAndPromptly) { expect_clean_stop_on(SIGINT, 45); }

TEST(DdsStartup, BadProfileOrDomainExitsWithStatusOneNotACrash) {
  Child wrong{{TT_DDS_TEST_PEER, "idle", "--profile-file", TT_LOCAL_PROFILE, "--profile", "no_such_profile",
               "--domain", "46"}};
  EXPECT_TRUE(exited_with(wrong.wait(15s), 1));
  Child domain{{TT_DDS_TEST_PEER, "idle", "--domain", "999"}};
  EXPECT_TRUE(exited_with(domain.wait(15s), 1));
}

// Watches tt/health of the other processes from this one.
class HealthWatcher {
 public:
  explicit HealthWatcher(int domain)
      : participant_{options(domain), "tt-test-health-watcher"},
        reader_{participant_, std::string{tt::topics::kHealth}} {
    loop_.on_data(reader_, [this] {
      reader_.take_all([this](const tt::Health& h, const auto&) {
        if (h.process_name() == "tt-test-idle") last_ = h;
      });
    });
    loop_.on_status(reader_, eprosima::fastdds::dds::StatusMask::liveliness_changed(),
                    [this](eprosima::fastdds::dds::StatusMask) { alive_ = reader_.liveliness().alive_count; });
  }
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    return loop_.run_until(done, timeout);
  }
  const std::optional<tt::Health>& last() const { return last_; }
  int alive() const { return alive_; }

 private:
  static tt::dds::DdsOptions options(int domain) {
    tt::dds::DdsOptions o;
    o.profile_file = TT_LOCAL_PROFILE;
    o.domain_id = domain;
    return o;
  }
  tt::dds::Participant participant_;
  tt::dds::Reader<tt::HealthPubSubType> reader_;
  tt::dds::WaitLoop loop_;
  std::optional<tt::Health> last_;
  int alive_{0};
};

TEST(DdsHealth, RunningProcessReportsAliveAndItsLastSampleSaysStopping) {
  constexpr int kDomain = 48;
  HealthWatcher watcher{kDomain};
  Child idle{peer("idle", kDomain)};
  ASSERT_TRUE(watcher.run_until(
      [&] { return watcher.last() && watcher.last()->mode() == tt::PROCESS_MODE_RUNNING; }, 20s));
  EXPECT_TRUE(watcher.last()->alive());
  EXPECT_GE(watcher.last()->header().seq(), 1U);
  idle.signal(SIGTERM);
  ASSERT_TRUE(watcher.run_until([&] { return !watcher.last()->alive(); }, 10s));
  EXPECT_EQ(watcher.last()->mode(), tt::PROCESS_MODE_STOPPING);
  EXPECT_TRUE(exited_with(idle.wait(5s), 0));
}

TEST(DdsHealth, KilledProcessIsNoticedThroughLiveliness) {
  // SIGKILL: no goodbye sample; only the liveliness QoS (lease 1 s) tells the watcher the peer is gone.
  constexpr int kDomain = 49;
  HealthWatcher watcher{kDomain};
  Child idle{peer("idle", kDomain)};
  ASSERT_TRUE(watcher.run_until([&] { return watcher.alive() == 1 && watcher.last(); }, 20s));
  idle.signal(SIGKILL);
  idle.wait(5s);
  const auto killed = Clock::now();
  ASSERT_TRUE(watcher.run_until([&] { return watcher.alive() == 0; }, 10s));
  const auto noticed = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - killed);
  EXPECT_LT(noticed.count(), 4000) << "noticed after " << noticed.count() << " ms";
  EXPECT_TRUE(watcher.last() && watcher.last()->alive());  // its last word was still "alive"
}

}  // namespace
