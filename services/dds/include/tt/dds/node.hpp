#pragma once
// What every tt process has: a logger, a participant, an event loop, a clock, and a Health publisher; and
// run_main(), so a service's main reads "parse options, build the app, run, stop cleanly":
//
//   int main(int argc, char** argv) {
//     return tt::dds::run_main("tt-ik", argc, argv, [](tt::dds::MainContext& ctx) {
//       IkOptions options = parse_ik_options(ctx.args);        // the service's own options; throw on bad ones
//       tt::dds::Node node{{.name = "tt-ik", .dds = ctx.dds, .time_base = options.time_base}};
//       IkService service{node, options};                       // creates its readers/writers, registers callbacks
//       node.run();                                             // until SIGINT/SIGTERM or node.stop()
//       return 0;
//     });
//   }

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/logger.h>

#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/options.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/shutdown.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/HealthPubSubTypes.h"

namespace tt::dds {

struct NodeOptions {
  std::string name;                 ///< process name: logger, participant and Health.process_name
  DdsOptions dds{};
  TimeBase time_base{TimeBase::wall};
  /// Health is written at this period on the steady clock; zero: no Health writer.
  std::chrono::milliseconds health_period{1000};
  /// run() reports RUNNING. False: the node stays STARTING until the service calls set_mode(RUNNING), for a
  /// service that cannot serve before an input arrives (tt-ik before the rig description), so that its peers
  /// can tell "alive" from "ready".
  bool running_on_run{true};
};

class Node {
 public:
  /// Creates, in order: the logger (make_process_logger), the participant, the Health writer, the loop. Throws
  /// DdsError or std::invalid_argument on a configuration error.
  explicit Node(NodeOptions options);
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  /// Writes a last Health (alive = false, STOPPING) and deletes the entities.
  ~Node();

  [[nodiscard]] const std::string& name() const noexcept { return options_.name; }
  [[nodiscard]] spdlog::logger& log() noexcept { return *logger_; }
  [[nodiscard]] Participant& participant() noexcept { return participant_; }
  [[nodiscard]] WaitLoop& loop() noexcept { return loop_; }
  [[nodiscard]] Clock& clock() noexcept { return clock_; }
  [[nodiscard]] ShutdownSignal& shutdown() noexcept { return ShutdownSignal::instance(); }

  /// Mode reported in Health (RUNNING once run() starts, unless set otherwise or running_on_run is false).
  /// A change of mode is published at once, not at the next health period.
  void set_mode(tt::ProcessMode mode);
  /// set_mode(mode), with Health.last_error replaced by `reason` (empty: cleared); e.g. STARTING, "waiting for
  /// the rig description". Logs nothing: the caller says what it wants logged.
  void set_mode(tt::ProcessMode mode, std::string reason);
  /// Logs `error` and reports it in Health.last_error (mode DEGRADED unless FAILED already).
  void report_error(std::string error);

  /// loop().run(), with Health RUNNING; returns on SIGINT/SIGTERM or stop().
  void run();
  void stop() noexcept { loop_.stop(); }

 private:
  void publish_health();

  NodeOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  Clock clock_;
  Participant participant_;
  std::optional<Writer<tt::HealthPubSubType>> health_writer_;
  WaitLoop loop_;
  std::mutex health_mutex_;
  tt::Health health_{};
  int health_readers_{0};  ///< matched Health readers at the last check: a new one gets a sample at once
};

/// What run_main hands the body: the arguments that are not DDS options, and the DDS options.
struct MainContext {
  std::string process_name;
  std::vector<std::string> args;  ///< argv[1..] without the DDS options
  DdsOptions dds;
  std::shared_ptr<spdlog::logger> log;
};

/// Installs the SIGINT/SIGTERM handling (before any DDS thread exists), creates the process logger, parses the
/// DDS options (parse_dds_options), and runs body. An exception escaping body (or the option parsing) is
/// logged as a critical error and gives exit status 1; otherwise body's return value is the exit status.
int run_main(std::string_view process_name, int argc, char** argv, const std::function<int(MainContext&)>& body);

}  // namespace tt::dds
