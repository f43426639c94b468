#include "truth_publisher.hpp"

#include <string>
#include <utility>

#include "tt/convert/vector.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::rig_emulator {

tt::TwinTruth to_truth(const dynamics::Model& model, const dynamics::Sample& s, std::int64_t stamp_ns) {
  tt::TwinTruth tr;
  tr.header().stamp_ns(stamp_ns);
  tr.position_base(convert::to_array(s.r_world));
  tr.orientation_wxyz(convert::to_wxyz(s.q_world_platform));
  tr.velocity_base(convert::to_array(s.v_world));
  tr.angular_velocity_body(convert::to_array(s.omega_body));
  tr.spring_length(convert::to_array(s.spring_length));
  tr.actuator_length(convert::to_array(s.length));
  tr.actuator_length_rate(convert::to_array(s.length_rate));
  tr.actuator_force(convert::to_array(s.force));
  tr.cable_tension(convert::to_array(s.tension));
  const Mat3& inertia = model.mechanism.platform.inertia_body;
  const double kinetic =
      0.5 * model.total_mass() * s.v_world.squaredNorm() + 0.5 * s.omega_body.dot(inertia * s.omega_body);
  tr.energy_kinetic(kinetic);
  tr.energy_total(s.energy);
  tr.energy_potential(s.energy - kinetic);
  return tr;
}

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
      tt::TwinTruth truth = to_truth(model_, sample, stamp_ns);
      (void)writer_.write(truth);
    }
    batch.clear();
  }
}

}  // namespace tt::rig_emulator
