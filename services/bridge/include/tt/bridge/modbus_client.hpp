#pragma once
// The bridge's Modbus/TCP client (libmodbus): one read of all input registers (FC 04) and one write of all
// holding registers (FC 16) per cycle, with short timeouts so a dead controller costs a cycle, not a hang.

#include <cstdint>
#include <string>

#include "tt/modbus_map/register_map.hpp"

struct _modbus;

namespace tt::bridge {

class ModbusClient {
 public:
  /// `response_timeout` bounds every request [s].
  ModbusClient(std::string host, int port, double response_timeout);
  ~ModbusClient();
  ModbusClient(const ModbusClient&) = delete;
  ModbusClient& operator=(const ModbusClient&) = delete;

  /// Opens the connection; false with `error` set when it fails.
  bool connect(std::string& error);
  void close();
  [[nodiscard]] bool connected() const { return connected_; }

  /// Reads and decodes the status; a transport failure closes the connection. Up to `misses_allowed`
  /// consecutive response timeouts are tolerated (a scheduling hiccup of the controller or of this host):
  /// `*missed` is set, the connection stays open (its input flushed), and the caller skips the cycle.
  [[nodiscard]] modbus_map::Result<modbus_map::ControllerStatus> read_status(const modbus_map::AxisRange& range,
                                                                            bool* missed = nullptr);
  void set_misses_allowed(int n) { misses_allowed_ = n; }
  /// Writes the holding registers; false with `error` (and the connection closed) on failure.
  bool write_command(const modbus_map::HoldingImage& image, std::string& error);

  [[nodiscard]] const std::string& endpoint() const { return endpoint_; }

 private:
  std::string host_;
  int port_;
  double response_timeout_;
  std::string endpoint_;
  _modbus* ctx_{nullptr};
  bool connected_{false};
  int misses_allowed_{0};
  int misses_{0};
};

}  // namespace tt::bridge
