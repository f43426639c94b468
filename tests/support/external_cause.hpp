#pragma once
// Evidence of a cause outside the project, for the few tests that may run again: a test retries only when one
// of these counters moved while it measured, and prints `RETRY: cause` with the figures (tests/run.sh counts
// those lines). Anything else is a failure.
//   - the kernel's UDP receive errors (/proc/net/snmp, Udp: InErrors and RcvbufErrors): datagrams the kernel
//     dropped before any process could read them;
//   - the time a process's threads spent runnable but waiting for a CPU (/proc/PID/task/*/schedstat, second
//     field): the scheduler, not the process, held it back.

#include <sys/types.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace tt::test {

/// The kernel's UDP receive error counters of this network namespace (InErrors + RcvbufErrors); 0 if unreadable.
inline std::uint64_t udp_receive_errors() {
  std::ifstream in("/proc/net/snmp");
  std::string header, values;
  while (std::getline(in, header)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    if (!std::getline(in, values)) break;
    std::istringstream h(header), v(values);
    std::string name, value;
    std::uint64_t sum = 0;
    while (h >> name && v >> value)
      if (name == "InErrors" || name == "RcvbufErrors") sum += std::stoull(value);
    return sum;
  }
  return 0;
}

/// Nanoseconds the threads of `pid` have spent runnable on a run queue, waiting for a CPU, so far; 0 if gone.
inline std::uint64_t run_queue_wait_ns(pid_t pid) {
  std::uint64_t sum = 0;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(task.path() / "schedstat");
    std::uint64_t on_cpu = 0, waiting = 0;
    if (in >> on_cpu >> waiting) sum += waiting;
  }
  return sum;
}

/// Counters at one instant, and what moved since.
struct ExternalCause {
  std::vector<pid_t> pids;
  std::uint64_t udp_errors{udp_receive_errors()};
  std::vector<std::uint64_t> wait_ns;

  explicit ExternalCause(std::vector<pid_t> watched) : pids(std::move(watched)) {
    for (const pid_t p : pids) wait_ns.push_back(run_queue_wait_ns(p));
  }
  /// The evidence if, since construction, the kernel dropped UDP datagrams or a watched process waited more than
  /// `max_wait_s` for a CPU; empty otherwise.
  [[nodiscard]] std::string evidence(double max_wait_s) const {
    std::string out;
    const std::uint64_t udp = udp_receive_errors() - udp_errors;
    if (udp > 0) out += "kernel UDP receive errors +" + std::to_string(udp) + " (/proc/net/snmp)";
    for (std::size_t i = 0; i < pids.size(); ++i) {
      const double waited = static_cast<double>(run_queue_wait_ns(pids[i]) - wait_ns[i]) * 1e-9;
      if (waited > max_wait_s) {
        char text[160];
        std::snprintf(text, sizeof text, "%spid %d waited %.3f s for a CPU (/proc/%d/task/*/schedstat, over %.3f s)",
                      out.empty() ? "" : "; ", static_cast<int>(pids[i]), waited, static_cast<int>(pids[i]),
                      max_wait_s);
        out += text;
      }
    }
    return out;
  }
};

}  // namespace tt::test
