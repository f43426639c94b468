#pragma once
// tt-bridge's DDS adapter: ActuatorCommand and RigControl in; RigState and RigDescription (backend hardware)
// out; the servo controller over Modbus/TCP. The cycle timer reads the controller, runs BridgeCore, writes
// the registers and publishes the state; the connection is re-opened with exponential backoff.

#include <cstdint>
#include <memory>
#include <string>

#include "tt/bridge/bridge_core.hpp"
#include "tt/bridge/modbus_client.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"

namespace tt::bridge {

struct BridgeOptions {
  BridgeConfig core{};
  std::string host{"127.0.0.1"};
  int port{1502};
  double rate_hz{500.0};
  double response_timeout{0.02};   ///< per Modbus request [s]
  int misses_allowed{2};           ///< consecutive read timeouts tolerated before the link counts as lost
  double backoff_min{0.1};         ///< first reconnect delay [s]
  double backoff_max{2.0};         ///< [s]
};

class BridgeNode {
 public:
  BridgeNode(dds::Node& node, BridgeOptions options);

 private:
  void on_cycle();
  void on_commands();
  void on_control();

  dds::Node& node_;
  BridgeOptions options_;
  BridgeCore core_;
  ModbusClient client_;
  dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  dds::Reader<tt::RigControlPubSubType> control_;
  dds::Writer<tt::RigStatePubSubType> states_;
  dds::Writer<tt::RigDescriptionPubSubType> description_;
  std::int64_t next_connect_ns_{0};
  double backoff_{0.0};
  std::string last_connect_error_{};
  tt::RigMode last_mode_{tt::RIG_MODE_DISABLED};
  bool published_once_{false};
  long missed_cycles_{0};
  std::int64_t statistics_since_ns_{0};
};

}  // namespace tt::bridge
