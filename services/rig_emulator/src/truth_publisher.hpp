#pragma once
// The test rig's truth: the emulated plant's true state (pose, twist, actuator lengths and forces, cable
// tensions, energy) on tt/twin/truth as tt::TwinTruth, so that tt-mission and the tests score the hardware path
// against the plant exactly as they score the twin path against tt-twin's truth. A real servo controller has
// no such output: only a test rig does, and no control-path process (tt-bridge, tt-ik, tt-planner) reads it.
// Every sample says so in header.writer_id (kTruthWriterId).
//
// The controller cycle (SCHED_FIFO, its own thread) hands each state to push(), which only copies it into a
// queue; a thread of normal priority writes the samples, so DDS never delays a controller cycle.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/msgs/TwinTruthPubSubTypes.h"

namespace tt::rig_emulator {

/// header.writer_id of the emulator's truth samples (the participant's name).
inline constexpr const char* kTruthWriterId = "tt-rig-emulator (test rig truth)";

class TruthPublisher {
 public:
  /// Creates the participant (named kTruthWriterId) and the writer on tt/twin/truth (its QoS profile: best
  /// effort), and starts the writing thread. Throws tt::dds::DdsError.
  TruthPublisher(const dds::DdsOptions& options, dynamics::Model model);
  ~TruthPublisher();
  TruthPublisher(const TruthPublisher&) = delete;
  TruthPublisher& operator=(const TruthPublisher&) = delete;

  /// The plant at `stamp_ns`; never blocks for longer than a copy (callable from the controller cycle).
  /// Samples beyond kQueueMax waiting are dropped, as a best-effort topic may drop them.
  void push(std::int64_t stamp_ns, const dynamics::Sample& sample);
  static constexpr std::size_t kQueueMax = 1000;

  /// Samples dropped because the writing thread fell behind.
  [[nodiscard]] long dropped() const;

 private:
  void run();

  dynamics::Model model_;
  dds::Participant participant_;
  dds::Writer<tt::TwinTruthPubSubType> writer_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<std::pair<std::int64_t, dynamics::Sample>> queue_;
  long dropped_{0};
  bool stop_{false};
  std::thread thread_;
};

}  // namespace tt::rig_emulator
