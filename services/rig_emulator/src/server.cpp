#include "tt/rig_emulator/server.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

namespace tt::rig_emulator {

namespace mm = tt::modbus_map;
using Clock = std::chrono::steady_clock;

namespace {

struct ModbusDeleter {
  void operator()(modbus_t* ctx) const { modbus_free(ctx); }
};
struct MappingDeleter {
  void operator()(modbus_mapping_t* m) const { modbus_mapping_free(m); }
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

void serve(Controller& controller, const ServerOptions& options, const std::atomic<bool>& stop) {
  std::unique_ptr<modbus_t, ModbusDeleter> ctx(modbus_new_tcp("127.0.0.1", options.port));
  if (!ctx) throw std::runtime_error(std::string("modbus_new_tcp: ") + modbus_strerror(errno));
  std::unique_ptr<modbus_mapping_t, MappingDeleter> mapping(
      modbus_mapping_new(0, 0, mm::kHoldingCount, mm::kInputCount));
  if (!mapping) throw std::runtime_error(std::string("modbus_mapping_new: ") + modbus_strerror(errno));
  const int listen_fd = modbus_tcp_listen(ctx.get(), 8);
  if (listen_fd < 0)
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(options.port) + ": " +
                             modbus_strerror(errno));
  sockaddr_in bound{};
  socklen_t bound_len = sizeof bound;
  ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&bound), &bound_len);
  const int port = ntohs(bound.sin_port);
  std::printf("listening 127.0.0.1:%d\n", port);
  std::fflush(stdout);
  spdlog::info("serving the register map (version {}) on 127.0.0.1:{}", mm::kMapVersion, port);

  std::mutex mutex;  // guards the mapping and holding_written_t between the controller thread and the replies
  double holding_written_t = -1.0;  // when the host last wrote the holding registers [s since start]
  const Clock::time_point start = Clock::now();
  {
    const mm::InputImage image = controller.step(0.0, std::span<const std::uint16_t>(mapping->tab_registers,
                                                                                     mm::kHoldingCount));
    std::copy(image.begin(), image.end(), mapping->tab_input_registers);
  }

  // The controller cycle: fixed period on the steady clock; the model time is the tick count times the period,
  // so a late tick catches up instead of stretching time.
  std::thread cycle([&] {
    std::vector<bool> applied(options.faults.size(), false);
    bool hung = false;
    long overruns = 0;
    for (long k = 1; !stop.load(); ++k) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(static_cast<double>(k) * options.cycle_period));
      std::this_thread::sleep_until(due);
      const double t = static_cast<double>(k) * options.cycle_period;
      for (std::size_t f = 0; f < options.faults.size(); ++f) {
        const Fault& fault = options.faults[f];
        if (applied[f] || t < fault.at_s) continue;
        switch (fault.kind) {
          case Fault::Kind::freeze: controller.freeze_sensor(fault.index); break;
          case Fault::Kind::stick: controller.stick_valve(fault.index); break;
          case Fault::Kind::break_spring: controller.break_spring(fault.index); break;
          case Fault::Kind::hang: hung = true; break;
          case Fault::Kind::corrupt: controller.corrupt_sensor(fault.index); break;
          case Fault::Kind::weaken: controller.weaken_spring(fault.index, fault.size); break;
          case Fault::Kind::payload: controller.add_payload(fault.size); break;
          case Fault::Kind::leak: controller.start_leak(fault.index, fault.size, t); break;
          case Fault::Kind::drift: controller.start_drift(fault.index, fault.size, t); break;
          default: continue;  // connection faults belong to the server loop
        }
        applied[f] = true;
        // The wall instant too: a monitor's detection time is measured against it (tests/monitor).
        const auto wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::system_clock::now().time_since_epoch()).count();
        spdlog::warn("fault injected at t = {:.3f} s (wall clock {} ns): {}", t, wall_ns, fault.text);
      }
      if (hung) continue;
      std::array<std::uint16_t, mm::kHoldingCount> holding{};
      double written_t = -1.0;
      {
        const std::lock_guard lock(mutex);
        std::copy_n(mapping->tab_registers, mm::kHoldingCount, holding.begin());
        written_t = holding_written_t;
      }
      const mm::InputImage image = controller.step(t, holding, written_t);
      {
        const std::lock_guard lock(mutex);
        std::copy(image.begin(), image.end(), mapping->tab_input_registers);
      }
      if (options.on_step) options.on_step(due, controller.simulator().sample());
      if (Clock::now() - due > std::chrono::milliseconds(20) && ++overruns % 100 == 1)
        spdlog::warn("controller cycle late by more than 20 ms ({} times)", overruns);
    }
  });

  std::vector<int> clients;
  std::vector<bool> dropped(options.faults.size(), false);
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!stop.load()) {
    const double t = seconds_since(start);
    bool refuse = false;
    double latency = 0.0;
    for (std::size_t f = 0; f < options.faults.size(); ++f) {
      const Fault& fault = options.faults[f];
      if (fault.kind == Fault::Kind::refuse && fault.active(t)) refuse = true;
      if (fault.kind == Fault::Kind::latency && fault.active(t)) latency = std::max(latency, fault.latency_s);
      if (fault.kind == Fault::Kind::drop && !dropped[f] && t >= fault.at_s) {
        dropped[f] = true;
        spdlog::warn("fault at t = {:.3f} s: {}: closing {} connection(s)", t, fault.text, clients.size());
        for (const int fd : clients) ::close(fd);
        clients.clear();
      }
    }
    fd_set readable;
    FD_ZERO(&readable);
    FD_SET(listen_fd, &readable);
    int max_fd = listen_fd;
    for (const int fd : clients) {
      FD_SET(fd, &readable);
      max_fd = std::max(max_fd, fd);
    }
    timeval timeout{0, 20000};
    const int n = ::select(max_fd + 1, &readable, nullptr, nullptr, &timeout);
    if (n < 0) {
      if (errno == EINTR) continue;
      spdlog::error("select: {}", std::strerror(errno));
      break;
    }
    if (n == 0) continue;
    if (FD_ISSET(listen_fd, &readable)) {
      const int fd = ::accept(listen_fd, nullptr, nullptr);
      if (fd >= 0) {
        if (refuse) {
          spdlog::warn("refusing a connection (fault injection)");
          ::close(fd);
        } else {
          spdlog::info("client connected (fd {})", fd);
          clients.push_back(fd);
        }
      }
    }
    for (auto it = clients.begin(); it != clients.end();) {
      const int fd = *it;
      if (!FD_ISSET(fd, &readable)) {
        ++it;
        continue;
      }
      modbus_set_socket(ctx.get(), fd);
      const int rc = modbus_receive(ctx.get(), query);
      if (rc > 0) {
        if (latency > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(latency));
        const std::lock_guard lock(mutex);
        modbus_reply(ctx.get(), query, rc, mapping.get());
        const int function = query[modbus_get_header_length(ctx.get())];
        if (function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS || function == MODBUS_FC_WRITE_SINGLE_REGISTER ||
            function == MODBUS_FC_WRITE_AND_READ_REGISTERS)
          holding_written_t = seconds_since(start);
        ++it;
      } else if (rc == -1) {
        spdlog::info("client disconnected (fd {})", fd);
        ::close(fd);
        it = clients.erase(it);
      } else {
        ++it;
      }
    }
  }
  cycle.join();
  for (const int fd : clients) ::close(fd);
  ::close(listen_fd);
}

}  // namespace tt::rig_emulator
