// The oracle of tt-calibrate's end-to-end test: does a twin with the calibrated rig file predict a run it was not
// fitted on better than one with the nominal rig file? Both models are driven by the run's recorded commands
// (tt::calibration::predict, as the lockstep twin applies them) from the same state, the twin's true state at the
// first measurement, and their actuator forces are scored against tt/twin/truth's (the measured ones carry
// sensor noise that no model predicts). Exit 0 when nominal error / calibrated error >= MIN_RATIO.
// usage: tt_calibration_prediction_check RUN.mcap NOMINAL_RIG.json CALIBRATED_RIG.json MIN_RATIO
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "tt/calibrate/recording_reader.hpp"
#include "tt/calibration/calibration.hpp"
#include "tt/dynamics/model.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

std::map<std::int64_t, tt::TwinTruth> truth_by_stamp(const std::string& path) {
  std::map<std::int64_t, tt::TwinTruth> out;
  const tt::mcap::Reader reader = tt::mcap::Reader::open(path);
  std::optional<std::uint16_t> channel;
  for (const auto& [id, ch] : reader.channels())
    if (ch.topic == tt::topics::kTwinTruth) channel = id;
  if (!channel) return out;
  for (const auto& m : reader.messages()) {
    if (m.channel_id != *channel) continue;
    tt::TwinTruth t;
    const bool ok = tt::calibrate::decode<tt::TwinTruthPubSubType>(m.data, t);
    if (ok) out[t.header().stamp_ns()] = t;
  }
  return out;
}

tt::dynamics::Model model_of(const std::string& rig_file) {
  tt::dynamics::Model m;
  tt::dynamics::apply(tt::load_rig_file(rig_file), m);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s RUN.mcap NOMINAL_RIG.json CALIBRATED_RIG.json MIN_RATIO\n", argv[0]);
    return 2;
  }
  try {
    const tt::calibrate::LoadedRecording run = tt::calibrate::read_recording(argv[1]);
    const auto truth = truth_by_stamp(argv[1]);
    const tt::dynamics::Model nominal = model_of(argv[2]);
    const tt::dynamics::Model calibrated = model_of(argv[3]);
    const double min_ratio = std::stod(argv[4]);
    std::optional<tt::dynamics::State> init = tt::calibration::initial_state(nominal, run.recording);
    if (!init) throw std::runtime_error("no usable measurement in the run");
    // The same start for both: the twin's true state at that instant.
    const auto first = truth.find(std::llround(init->t * 1e9));
    if (first == truth.end()) throw std::runtime_error("no truth sample at the first measurement");
    const tt::TwinTruth& t0 = first->second;
    init->r_world = {t0.position_base()[0], t0.position_base()[1], t0.position_base()[2]};
    const auto& q = t0.orientation_wxyz();
    init->q_world_platform = tt::dynamics::Quat(q[0], q[1], q[2], q[3]);
    init->v_world = {t0.velocity_base()[0], t0.velocity_base()[1], t0.velocity_base()[2]};
    init->omega_body = {t0.angular_velocity_body()[0], t0.angular_velocity_body()[1], t0.angular_velocity_body()[2]};
    auto force_error = [&](const tt::dynamics::Model& m) {
      const tt::calibration::Prediction p = tt::calibration::predict(m, run.recording, *init);
      if (!p.ok) throw std::runtime_error("prediction failed: " + p.message);
      double e2 = 0;
      std::size_t n = 0;
      for (std::size_t j = 0; j < p.t.size(); ++j) {
        const auto it = truth.find(std::llround(p.t[j] * 1e9));
        if (it == truth.end()) continue;
        const auto& f = it->second.actuator_force();
        e2 += (p.force[j] - tt::Vec3(f[0], f[1], f[2])).squaredNorm();
        ++n;
      }
      if (n == 0) throw std::runtime_error("no truth sample at any prediction instant");
      return std::make_pair(std::sqrt(e2 / static_cast<double>(3 * n)), n);
    };
    const auto [before, n_before] = force_error(nominal);
    const auto [after, n_after] = force_error(calibrated);
    const double ratio = before / after;
    std::printf("actuator force prediction against the truth over %zu samples: nominal rig %.4g N rms, calibrated rig "
                "%.4g N rms, ratio %.1f (at least %.1f)\n",
                n_after, before, after, ratio, min_ratio);
    (void)n_before;
    return ratio >= min_ratio ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prediction check: %s\n", e.what());
    return 2;
  }
}
