#include "tt/rig_safety/command_follower.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tt/core/time.hpp"

namespace tt::rig {

CommandFollower::CommandFollower(double command_timeout) : command_timeout_(command_timeout) {
  if (!std::isfinite(command_timeout) || !(command_timeout > 0))
    throw std::invalid_argument("command follower: the command timeout must be finite and > 0 s");
}

void CommandFollower::reset() {
  has_command_ = false;
  acceleration_.setZero();
  blend_offset_.setZero();
}

void CommandFollower::on_command(const Vec3& length, const Vec3& rate, std::int64_t stamp_ns, std::int64_t steady_ns,
                                 std::int64_t late_ns) {
  const std::int64_t for_ns = steady_ns - (late_ns >= 0 && late_ns <= kLateMax ? late_ns : 0);
  // Where the target stands now on the stream so far (its blend and the hold at the timeout included), to start
  // the new command from: a stream resuming after the hold starts from the held target, not from where the
  // old ramp would have run on to meanwhile.
  const std::optional<FollowerTarget> before = target(steady_ns);
  // The path's acceleration from the rates of this command and the one before (by their stamps), so that a
  // stream that comes late is extrapolated along a parabola rather than a tangent: over a 50 ms gap on eq. 31
  // (~10 m/s^2 along the stroke) the tangent is 12 mm off, the parabola ~1 mm.
  // A command at rest (every |rate| below kMovingRate: the end of a goal, the feed-forward following the
  // platform's settling sway) is extrapolated along its tangent only: the sway's acceleration would carry a
  // stream that ended at rest off along a parabola (0.4 mm within the 0.1 s to the next goal after eq. 31,
  // measured: the blend back rang the platform by +-0.3 mm through eq. 32).
  acceleration_.setZero();
  if (has_command_ && rate.cwiseAbs().maxCoeff() > kMovingRate) {
    const double dt = seconds(stamp_ns - stamp_ns_);
    if (stamp_ns != 0 && dt > 0.0 && dt <= kAccelerationGapMax) {
      acceleration_ = (rate - rate_) / dt;
      if (!acceleration_.allFinite()) acceleration_.setZero();
    }
  }
  has_command_ = true;
  length_ = length;
  rate_ = rate;
  stamp_ns_ = stamp_ns;
  for_steady_ns_ = for_ns;
  // A stream that resumes after a gap, or a command off the extrapolated path, would step the target; the step
  // is spread over kBlendTime instead (a hydraulic axis answers a step at once and the lightly damped platform
  // rings). A step below kBlendMin is the stream's own extrapolation error and is taken at once: blended, each
  // would linger for kBlendTime, and on a consistent stream they add up to a lag (measured in wall-clock eq. 31:
  // max error 10 um instead of 4 um; 0.6 mm if the extrapolation were the tangent alone).
  blend_offset_.setZero();
  if (before) {
    const Vec3 jump = before->length - extrapolate(length_, rate_, acceleration_, for_ns, steady_ns).length;
    const double step = jump.cwiseAbs().maxCoeff();
    if (jump.allFinite() && step >= kBlendMin && step <= kBlendMax) {
      blend_offset_ = jump;
      blend_start_ns_ = steady_ns;
    }
  }
}

std::optional<FollowerTarget> CommandFollower::target(std::int64_t now_ns) const {
  if (!has_command_) return std::nullopt;
  // A stream that stopped holds where its extrapolation is at the command timeout.
  const std::int64_t until_ns =
      std::min(now_ns, for_steady_ns_ + static_cast<std::int64_t>(std::llround(command_timeout_ * 1e9)));
  FollowerTarget t = extrapolate(length_, rate_, acceleration_, for_steady_ns_, until_ns);
  if (until_ns < now_ns) t.rate.setZero();
  t.length += blend_offset(now_ns);
  if (seconds(now_ns - blend_start_ns_) < kBlendTime) t.rate -= blend_offset_ / kBlendTime;
  return t;
}

double CommandFollower::age(std::int64_t now_ns) const { return has_command_ ? seconds(now_ns - for_steady_ns_) : 0.0; }

FollowerTarget CommandFollower::extrapolate(const Vec3& length, const Vec3& rate, const Vec3& acceleration,
                                            std::int64_t for_ns, std::int64_t now_ns) const {
  const double age = seconds(now_ns - for_ns);
  // Second order for the first kAccelerationHold of the extrapolation, then along the tangent it reached: a
  // parabola held for long would run off faster than the stream could have meant.
  const double accelerated = std::clamp(age, 0.0, kAccelerationHold);
  FollowerTarget t;
  t.rate = rate + acceleration * accelerated;
  t.length = length + rate * age + acceleration * (accelerated * (age - 0.5 * accelerated));
  return t;
}

Vec3 CommandFollower::blend_offset(std::int64_t now_ns) const {
  const double w = 1.0 - seconds(now_ns - blend_start_ns_) / kBlendTime;
  return w > 0.0 ? Vec3(blend_offset_ * std::min(w, 1.0)) : Vec3(Vec3::Zero());
}

}  // namespace tt::rig
