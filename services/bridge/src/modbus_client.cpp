#include "tt/bridge/modbus_client.hpp"

#include "tt/bridge/bridge_core.hpp"

#include <cerrno>
#include <cmath>
#include <stdexcept>

#include <modbus/modbus.h>

namespace tt::bridge {

namespace mm = tt::modbus_map;

ModbusClient::ModbusClient(std::string host, int port, double response_timeout)
    : host_(std::move(host)), port_(port), response_timeout_(response_timeout),
      endpoint_(host_ + ":" + std::to_string(port_)) {
  ctx_ = modbus_new_tcp(host_.c_str(), port_);
  if (ctx_ == nullptr) throw std::invalid_argument("cannot make a Modbus/TCP context for " + endpoint_);
  const auto sec = static_cast<std::uint32_t>(response_timeout_);
  const auto usec = static_cast<std::uint32_t>(std::lround((response_timeout_ - sec) * 1e6));
  modbus_set_response_timeout(ctx_, sec, usec);
  modbus_set_byte_timeout(ctx_, sec, usec);
}

ModbusClient::~ModbusClient() {
  close();
  modbus_free(ctx_);
}

bool ModbusClient::connect(std::string& error) {
  close();
  if (modbus_connect(ctx_) != 0) {
    error = std::string("connect ") + endpoint_ + ": " + modbus_strerror(errno);
    return false;
  }
  connected_ = true;
  return true;
}

void ModbusClient::close() {
  if (connected_) modbus_close(ctx_);
  connected_ = false;
}

mm::Result<mm::ControllerStatus> ModbusClient::read_status(const mm::AxisRange& range, bool* missed) {
  if (missed != nullptr) *missed = false;
  if (!connected_) return {std::nullopt, "not connected to " + endpoint_};
  mm::InputImage regs{};
  const int n = modbus_read_input_registers(ctx_, 0, mm::kInputCount, regs.data());
  if (n != mm::kInputCount) {
    const int err = errno;
    const std::string why = std::string("read ") + endpoint_ + ": " + modbus_strerror(err);
    // A timeout, or the late reply to a timed-out request (wrong transaction id: EMBBADDATA), is a miss.
    if ((err == ETIMEDOUT || err == EMBBADDATA) && missed != nullptr && misses_ < misses_allowed_) {
      ++misses_;
      modbus_flush(ctx_);  // a late reply must not be taken for the next one
      *missed = true;
      return {std::nullopt, why};
    }
    misses_ = 0;
    close();
    return {std::nullopt, why};
  }
  misses_ = 0;
  mm::Result<mm::ControllerStatus> status = mm::decode_status(regs, range);
  if (!status.ok()) status.error = std::string(kRejectedPrefix) + status.error;
  return status;
}

bool ModbusClient::write_command(const mm::HoldingImage& image, std::string& error) {
  if (!connected_) {
    error = "not connected to " + endpoint_;
    return false;
  }
  if (modbus_write_registers(ctx_, 0, mm::kHoldingCount, image.data()) != mm::kHoldingCount) {
    error = std::string("write ") + endpoint_ + ": " + modbus_strerror(errno);
    close();
    return false;
  }
  return true;
}

}  // namespace tt::bridge
