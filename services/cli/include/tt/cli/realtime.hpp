#pragma once
// `--realtime PRIO` of the rig-side processes (tt-bridge, tt-rig-emulator), as systemd's
// CPUSchedulingPolicy=fifo gives them on a rig computer.

#include <cstring>

#include <pthread.h>
#include <sched.h>
#include <spdlog/logger.h>

namespace tt::cli {

/// SCHED_FIFO at `priority` for the calling thread, inherited by every thread it creates afterwards. A refusal
/// (no root or CAP_SYS_NICE) is not fatal: the process still works, only its timing may suffer on a loaded
/// host, which the warning says. `what` names what runs under it in the log line.
inline void set_realtime(int priority, spdlog::logger& log, const char* what) {
  sched_param param{};
  param.sched_priority = priority;
  if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); err != 0)
    log.warn("--realtime {}: SCHED_FIFO refused ({}); running at normal priority", priority, std::strerror(err));
  else
    log.info("{} under SCHED_FIFO priority {}", what, priority);
}

}  // namespace tt::cli
