#include "tt/dds/node.hpp"

#include <csignal>
#include <cstdio>
#include <exception>

#include <spdlog/spdlog.h>

#include "tt/dds/logging.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::dds {

Node::Node(NodeOptions options)
    : options_{std::move(options)},
      logger_{make_process_logger(options_.name)},
      clock_{options_.time_base},
      participant_{options_.dds, options_.name} {
  health_.process_name(options_.name);
  health_.alive(true);
  health_.mode(tt::PROCESS_MODE_STARTING);
  if (options_.health_period > std::chrono::milliseconds::zero()) {
    health_writer_.emplace(participant_, std::string{tt::topics::kHealth});
    loop_.every(options_.health_period, [this] { publish_health(); });
    // Health is volatile: a peer that joins hears the mode at once, not up to a health period later (the planner
    // waits for tt-ik's RUNNING before it accepts a goal).
    loop_.every(std::chrono::milliseconds{100}, [this] {
      const int matched = health_writer_->matched_readers();
      if (matched > health_readers_) publish_health();
      health_readers_ = matched;
    });
    publish_health();
  }
  logger_->info("domain {}, {} time", participant_.domain_id(), to_string(clock_.base()));
}

Node::~Node() {
  if (health_writer_) {
    {
      std::lock_guard lock{health_mutex_};
      health_.alive(false);
      health_.mode(tt::PROCESS_MODE_STOPPING);
    }
    publish_health();
    // Bounded: a reader that went away must not hold up the exit.
    health_writer_->wait_for_acknowledgments(std::chrono::milliseconds{200});
  }
  logger_->info("stopped");
  logger_->flush();
}

void Node::set_mode(tt::ProcessMode mode) {
  bool changed = false;
  {
    std::lock_guard lock{health_mutex_};
    changed = health_.mode() != mode;
    health_.mode(mode);
  }
  if (changed) publish_health();
}

void Node::set_mode(tt::ProcessMode mode, std::string reason) {
  bool changed = false;
  {
    std::lock_guard lock{health_mutex_};
    changed = health_.mode() != mode || health_.last_error() != reason;
    health_.mode(mode);
    health_.last_error_stamp_ns(reason.empty() ? 0 : clock_.now_ns());
    health_.last_error(std::move(reason));
  }
  if (changed) publish_health();
}

void Node::report_error(std::string error) {
  logger_->error("{}", error);
  std::lock_guard lock{health_mutex_};
  health_.last_error(std::move(error));
  health_.last_error_stamp_ns(clock_.now_ns());
  if (health_.mode() != tt::PROCESS_MODE_FAILED) health_.mode(tt::PROCESS_MODE_DEGRADED);
}

void Node::publish_health() {
  if (!health_writer_) return;
  std::lock_guard lock{health_mutex_};
  health_.header().stamp_ns(clock_.now_ns());
  health_writer_->write(health_);
}

void Node::run() {
  {
    std::lock_guard lock{health_mutex_};
    if (options_.running_on_run && health_.mode() == tt::PROCESS_MODE_STARTING) health_.mode(tt::PROCESS_MODE_RUNNING);
  }
  publish_health();  // peers learn the mode now, not a health period later
  logger_->info("running");
  loop_.run();
  const int signal_number = shutdown().signal_number();
  if (signal_number != 0) {
    logger_->info("stopping on {}", signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM"
                                                                                                  : "a signal");
  } else {
    logger_->info("stopping");
  }
}

int run_main(std::string_view process_name, int argc, char** argv, const std::function<int(MainContext&)>& body) {
  // First: no DDS thread may exist yet that could take a signal before the handlers are in place.
  ShutdownSignal::instance();
  std::shared_ptr<spdlog::logger> log;
  try {
    log = make_process_logger(process_name);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(process_name.size()), process_name.data(), e.what());
    return 1;
  }
  try {
    MainContext context{std::string{process_name}, {}, {}, log};
    for (int i = 1; i < argc; ++i) context.args.emplace_back(argv[i]);
    context.dds = parse_dds_options(context.args);
    const int status = body(context);
    log->flush();
    return status;
  } catch (const std::exception& e) {
    log->critical("{}", e.what());
    log->flush();
    return 1;
  }
}

}  // namespace tt::dds
