#include "tt/view/send_queue.hpp"

#include <algorithm>
#include <utility>

namespace tt::view {

SendQueue::SendQueue(std::size_t max_frames, std::size_t max_bytes) : max_frames_{max_frames}, max_bytes_{max_bytes} {}

void SendQueue::push(QueuedFrame frame) {
  if (frame.bytes.size() > max_bytes_) {  // it could never be sent whole: keep what is queued instead
    ++dropped_;
    return;
  }
  const ChannelId channel = frame.channel;
  bytes_ += frame.bytes.size();
  frames_.push_back(std::move(frame));
  while (over_bounds()) drop_for(channel);
}

void SendQueue::drop_for(ChannelId channel) {
  auto victim = std::find_if(frames_.begin(), frames_.end(), [&](const QueuedFrame& f) { return f.channel == channel; });
  // The frame just pushed is of `channel`, so there is always one; it is the newest, though: when it is the
  // only one of its channel, the oldest frame of all goes instead.
  if (std::next(victim) == frames_.end()) victim = frames_.begin();
  bytes_ -= victim->bytes.size();
  frames_.erase(victim);
  ++dropped_;
}

std::optional<QueuedFrame> SendQueue::pop() {
  if (frames_.empty()) return std::nullopt;
  QueuedFrame frame = std::move(frames_.front());
  frames_.pop_front();
  bytes_ -= frame.bytes.size();
  return frame;
}

bool StallWatch::update(std::chrono::steady_clock::time_point now, bool backlogged) {
  if (!backlogged) {
    backlogged_since_.reset();
    return false;
  }
  if (!backlogged_since_) backlogged_since_ = now;
  return now - *backlogged_since_ > limit_;
}

}  // namespace tt::view
