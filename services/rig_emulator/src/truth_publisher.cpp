#include "truth_publisher.hpp"

#include <string>
#include <utility>

#include "tt/convert/dynamics_model.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::rig_emulator {


TruthPublisher::TruthPublisher(const dds::DdsOptions& options, dynamics::Model model)
    : model_(std::move(model)),
      participant_(options, kTruthWriterId),
      writer_(participant_, std::string(topics::kTwinTruth)),
      thread_([this] { run(); }) {}

TruthPublisher::~TruthPublisher() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void TruthPublisher::push(std::int64_t stamp_ns, const dynamics::Sample& sample) {
  {
    const std::lock_guard lock(mutex_);
    if (queue_.size() >= kQueueMax) {
      ++dropped_;
      return;
    }
    queue_.emplace_back(stamp_ns, sample);
  }
  wake_.notify_one();
}

long TruthPublisher::dropped() const {
  const std::lock_guard lock(mutex_);
  return dropped_;
}

void TruthPublisher::run() {
  std::vector<std::pair<std::int64_t, dynamics::Sample>> batch;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      batch.swap(queue_);
    }
    for (const auto& [stamp_ns, sample] : batch) {
      tt::TwinTruth truth = convert::twin_truth_from(model_, sample, stamp_ns);
      (void)writer_.write(truth);
    }
    batch.clear();
  }
}

}  // namespace tt::rig_emulator
