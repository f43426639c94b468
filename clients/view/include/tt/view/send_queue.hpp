#pragma once
// What a slow client costs: a bounded queue of frames per client, down-sampled when full, and the rule that
// drops a client that stays behind. Pure (no sockets): tt-view's socket thread drains the queue into the
// socket only while the socket's own buffer is below a limit, so a client that reads slowly fills this queue,
// never the process's memory.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "tt/view/protocol.hpp"

namespace tt::view {

struct QueuedFrame {
  ChannelId channel{};
  std::string bytes;  ///< a complete binary frame (message_data_frame)
};

class SendQueue {
 public:
  /// At most `max_frames` frames and `max_bytes` bytes are held.
  SendQueue(std::size_t max_frames, std::size_t max_bytes);

  /// Appends `frame`. While the queue is over a bound, the oldest frame of the same channel is dropped (a
  /// fast topic is down-sampled to its newest samples, and a slow one, such as a goal status, keeps its
  /// place), or, when the queue holds none of that channel, the oldest frame. A frame larger than the byte
  /// bound is dropped at once.
  void push(QueuedFrame frame);
  /// The oldest frame, removed; nullopt when empty.
  [[nodiscard]] std::optional<QueuedFrame> pop();

  [[nodiscard]] bool empty() const noexcept { return frames_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return frames_.size(); }
  [[nodiscard]] std::size_t bytes() const noexcept { return bytes_; }
  /// Frames dropped since the queue was made.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  [[nodiscard]] bool over_bounds() const noexcept { return frames_.size() > max_frames_ || bytes_ > max_bytes_; }
  void drop_for(ChannelId channel);

  std::size_t max_frames_;
  std::size_t max_bytes_;
  std::deque<QueuedFrame> frames_;
  std::size_t bytes_{0};
  std::uint64_t dropped_{0};
};

/// Drops a client that has had a backlog without a break for longer than `limit`: one that does not keep up
/// even down-sampled.
class StallWatch {
 public:
  explicit StallWatch(std::chrono::nanoseconds limit) : limit_{limit} {}
  /// Called after each attempt to drain the queue; true when the client should be dropped.
  [[nodiscard]] bool update(std::chrono::steady_clock::time_point now, bool backlogged);

 private:
  std::chrono::nanoseconds limit_;
  std::optional<std::chrono::steady_clock::time_point> backlogged_since_;
};

}  // namespace tt::view
