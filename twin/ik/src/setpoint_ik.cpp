#include "tt/ik/setpoint_ik.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tt/core/limits.hpp"
#include "tt/core/workspace.hpp"

namespace tt::ik {

using namespace tt::feedforward;  // the feed-forward this logic runs, setpoint by setpoint

namespace {

// The order in which a rejection names its reason when several limits are broken.
int priority(IkReason r) {
  switch (r) {
    case IkReason::not_finite: return 0;
    case IkReason::no_equilibrium: return 1;
    case IkReason::out_of_stroke: return 2;
    case IkReason::speed_limit: return 3;
    case IkReason::unstable: return 4;
    case IkReason::actuator_pulls: return 5;
    case IkReason::force_limit: return 6;
    case IkReason::cable_slack: return 7;
    case IkReason::near_singularity: return 8;
    case IkReason::internal: return 9;
    case IkReason::ok: return 10;
  }
  return 10;
}

template <class... Args> std::string format(const char* pattern, Args... args) {
  char buffer[192];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

// Why `next`, dt after `last`, does not continue last's motion (empty if it does). The planner starts a goal at
// rest where it believes the rig is; after an aborted or faulted goal that is not where the last setpoint was
// going, and stepping the orientation across that jump gives commanded rates of metres per second. The
// trapezoidal prediction is exact to dt^3 jerk / 12 (0.1 um at 2 ms and 100 m/s^3).
std::string discontinuity(const CentroidSample& last, const CentroidSample& next, double dt) {
  constexpr double kPositionTolerance = 1e-4;  // [m]
  constexpr double kVelocityTolerance = 1e-2;  // [m/s]
  const double dr = (next.position - last.position - 0.5 * dt * (last.velocity + next.velocity)).norm();
  const double dv = (next.velocity - last.velocity - 0.5 * dt * (last.acceleration + next.acceleration)).norm();
  if (dr <= kPositionTolerance && dv <= kVelocityTolerance) return {};
  return format("the new goal does not continue the previous one's motion: off by %.3g m, %.3g m/s", dr, dv);
}

bool finite(const CentroidSample& c) {
  return c.position.allFinite() && c.velocity.allFinite() && c.acceleration.allFinite();
}

IkReason reason_of(Limit limit) {
  switch (limit) {
    case Limit::no_equilibrium: return IkReason::no_equilibrium;
    case Limit::below_base:
    case Limit::stroke_min:
    case Limit::stroke_max: return IkReason::out_of_stroke;
    case Limit::speed_max:
    case Limit::acceleration_max: return IkReason::speed_limit;
    case Limit::force_min: return IkReason::actuator_pulls;
    case Limit::force_max: return IkReason::force_limit;
    case Limit::cable_slack: return IkReason::cable_slack;
    case Limit::unstable: return IkReason::unstable;
    case Limit::singular: return IkReason::near_singularity;
    case Limit::not_finite: return IkReason::not_finite;
  }
  return IkReason::internal;
}

IkReason reason_of_status(Status s) {
  switch (s) {
    case Status::ok: return IkReason::ok;
    case Status::non_finite: return IkReason::not_finite;
    case Status::singular: return IkReason::near_singularity;
    case Status::degenerate_length: return IkReason::out_of_stroke;
    case Status::invalid_time: return IkReason::internal;
  }
  return IkReason::internal;
}

// The limits of the command itself (lengths, rates, accelerations, forces), wherever its pose came from.
void check_command(const Mechanism& mech, const Evaluation& e, LimitViolations& out) {
  check_stroke(mech, Quantity::length, e.length, out);
  check_stroke(mech, Quantity::length_commanded, e.length_commanded, out);
  check_speed(mech, Quantity::length_rate, e.length_rate, out);
  check_speed(mech, Quantity::length_rate_commanded, e.length_commanded_rate, out);
  check_acceleration(mech, e.length_acceleration, out);
  check_forces(mech, e.force, out);
}

}  // namespace

IkMode parse_ik_mode(std::string_view text) {
  if (text == "dynamic") return IkMode::dynamic;
  if (text == "quasi-static" || text == "quasi_static") return IkMode::quasi_static;
  throw std::invalid_argument("IK mode '" + std::string(text) + "': expected dynamic or quasi-static");
}

const char* to_string(IkMode mode) { return mode == IkMode::dynamic ? "dynamic" : "quasi-static"; }

const char* to_string(IkReason reason) {
  switch (reason) {
    case IkReason::ok: return "ok";
    case IkReason::not_finite: return "not_finite";
    case IkReason::out_of_stroke: return "out_of_stroke";
    case IkReason::speed_limit: return "speed_limit";
    case IkReason::no_equilibrium: return "no_equilibrium";
    case IkReason::unstable: return "unstable";
    case IkReason::actuator_pulls: return "actuator_pulls";
    case IkReason::force_limit: return "force_limit";
    case IkReason::cable_slack: return "cable_slack";
    case IkReason::near_singularity: return "near_singularity";
    case IkReason::internal: return "internal";
  }
  return "unknown";
}

SetpointIk::SetpointIk(FeedForwardModel model, SetpointIkOptions options)
    : model_(std::move(model)), options_(options), loaded_model_(model_) {
  validate(model_);
  if (!(std::isfinite(options_.max_gap) && options_.max_gap > 0.0))
    throw std::invalid_argument("SetpointIkOptions.max_gap must be positive");
  if (!(std::isfinite(options_.report_period) && options_.report_period >= 0.0))
    throw std::invalid_argument("SetpointIkOptions.report_period must be >= 0");
  if (!(std::isfinite(options_.max_step) && options_.max_step > 0.0))
    throw std::invalid_argument("SetpointIkOptions.max_step must be positive");
}

void SetpointIk::reset() {
  track_.reset();
  after_rejection_ = false;
}

const FeedForwardModel& SetpointIk::model_with_payload(double payload_mass) {
  const double total = model_.payload_mass + payload_mass;
  if (loaded_model_.payload_mass != total) {
    loaded_model_ = model_;
    loaded_model_.payload_mass = total;
  }
  return loaded_model_;
}

SetpointAnswer SetpointIk::on_setpoint(const SetpointInput& setpoint) {
  SetpointAnswer out;
  try {
    out = answer(setpoint);
  } catch (const std::exception& e) {
    out = SetpointAnswer{};
    out.reason = IkReason::internal;
    out.reason_text = std::string("internal error: ") + e.what();
  }
  if (!out.accepted()) {
    out.command.reset();
    track_.reset();  // the rig did not get this one: whatever follows starts again at rest
  }
  after_rejection_ = !out.accepted();
  decide_report(setpoint, out);
  return out;
}

SetpointAnswer SetpointIk::answer(const SetpointInput& setpoint) {
  SetpointAnswer out;
  const auto reject = [&](IkReason reason, std::string text) {
    out.reason = reason;
    out.reason_text = std::move(text);
    return out;
  };
  if (!finite(setpoint.centroid)) return reject(IkReason::not_finite, "NaN or infinity in the setpoint's r, v or a");
  if (!std::isfinite(setpoint.payload_mass)) return reject(IkReason::not_finite, "NaN or infinity in payload_mass");
  if (setpoint.payload_mass < 0.0)
    return reject(IkReason::internal, format("payload_mass = %g kg must be >= 0", setpoint.payload_mass));

  if (is_repeat(setpoint)) {
    out.repeated = true;
    out.command = track_->last_command;
    out.evaluation = track_->last_evaluation;
    return out;
  }

  const FeedForwardModel& model = model_with_payload(setpoint.payload_mass);
  // Where the rig would rest must exist whatever the mode (the rig holds the last command).
  const WorkspaceVerdict rest = check_workspace(model.mechanism, setpoint.centroid.position, static_load(model));
  if (!rest.violations.empty() && rest.violations.front().limit == Limit::no_equilibrium)
    return reject(IkReason::no_equilibrium, "no static equilibrium under the load at the setpoint's centroid");

  out.first_of_goal = !track_ || track_->goal_id != setpoint.goal_id;
  Step step;
  if (options_.mode == IkMode::quasi_static) {
    step = step_quasi_static(model, setpoint);
  } else {
    try {
      step = step_dynamic(model, setpoint, out.first_of_goal);
    } catch (const std::runtime_error& ex) {
      return reject(IkReason::no_equilibrium, ex.what());
    }
  }
  out.restarted = step.restarted;
  out.reason_text = step.note;
  out.evaluation = step.evaluation;
  const Evaluation& e = step.evaluation;
  if (e.status != Status::ok) return reject(reason_of_status(e.status), std::string("feed-forward failed: ") + to_string(e.status));

  std::vector<Violation> broken = violations(model, setpoint, rest, step);
  if (!broken.empty()) {
    std::stable_sort(broken.begin(), broken.end(),
                     [](const Violation& a, const Violation& b) { return priority(a.reason) < priority(b.reason); });
    std::string text = broken.front().text;
    for (std::size_t i = 1; i < broken.size(); ++i) text += "; " + broken[i].text;
    return reject(broken.front().reason, text);
  }

  if (e.saturated) {
    const double needed = e.spool_command.cwiseAbs().maxCoeff();
    if (!out.reason_text.empty()) out.reason_text += "; ";
    out.reason_text += format("hydraulic valve saturated (spool command %.3f of full)", needed);
  }
  out.command = IkCommand{.length_commanded = e.length_commanded,
                          .length_rate_commanded = e.length_commanded_rate,
                          .force_feedforward = e.force};
  step.track.last_command = *out.command;
  step.track.last_evaluation = e;
  track_ = std::move(step.track);
  return out;
}

std::string SetpointIk::restart_reason(const SetpointInput& setpoint, bool first_of_goal) const {
  if (!track_) return after_rejection_ ? "after a rejected setpoint" : "first setpoint";
  if (first_of_goal && !options_.continue_across_goals) return "new goal";
  if (setpoint.stamp_ns <= track_->last_ns) return "stamp did not advance";
  const double gap = static_cast<double>(setpoint.stamp_ns - track_->last_ns) * 1e-9;
  if (gap > options_.max_gap) return format("gap of %.4f s", gap);
  if (track_->payload_mass != setpoint.payload_mass) return "payload changed";
  if (first_of_goal) return discontinuity(track_->last_point.centroid, setpoint.centroid, gap);
  return {};
}

SetpointIk::Step SetpointIk::step_quasi_static(const FeedForwardModel& model, const SetpointInput& setpoint) const {
  PathPoint point;
  point.centroid = setpoint.centroid;
  Step out;
  out.evaluation = quasi_static(model, point);
  out.track = Track{.goal_id = std::string(setpoint.goal_id), .t0_ns = setpoint.stamp_ns, .last_ns = setpoint.stamp_ns,
                    .payload_mass = setpoint.payload_mass, .last_point = point, .state = {},
                    .last_command = {}, .last_evaluation = {}};
  return out;
}

SetpointIk::Step SetpointIk::step_dynamic(const FeedForwardModel& model, const SetpointInput& setpoint,
                                          bool first_of_goal) {
  PathPoint point;
  point.centroid = setpoint.centroid;
  Step out;
  if (const std::string why = restart_reason(setpoint, first_of_goal); !why.empty()) {
    out.restarted = true;
    out.note = "feed-forward started at rest (" + why + ")";
    point.time = 0.0;
    const OrientationState state = equilibrium_state(model, point);
    out.evaluation = evaluate(model, state, point);
    out.track = Track{.goal_id = std::string(setpoint.goal_id), .t0_ns = setpoint.stamp_ns,
                      .last_ns = setpoint.stamp_ns, .payload_mass = setpoint.payload_mass, .last_point = point,
                      .state = state, .last_command = {}, .last_evaluation = {}};
    return out;
  }
  if (first_of_goal) {
    // The stream goes on without a gap, so does the platform's motion: keep its orientation state (a start at
    // rest would leave the rig's remaining orientation oscillation uncompensated) and re-base the time.
    track_->goal_id = std::string(setpoint.goal_id);
    track_->last_point.time = 0.0;
    track_->state.time = 0.0;
    track_->t0_ns = track_->last_ns;
    out.note = "feed-forward continues from the previous goal's last setpoint";
  }
  point.time = static_cast<double>(setpoint.stamp_ns - track_->t0_ns) * 1e-9;
  const StepResult r = step(model, track_->state, track_->last_point, point, options_.max_step);
  out.evaluation = r.evaluation;
  out.track = *track_;
  out.track.last_ns = setpoint.stamp_ns;
  out.track.last_point = point;
  out.track.state = r.state;
  return out;
}

std::vector<SetpointIk::Violation> SetpointIk::violations(const FeedForwardModel& model,
                                                          const SetpointInput& setpoint,
                                                          const WorkspaceVerdict& rest, const Step& step) const {
  const Mechanism& mech = model.mechanism;
  const Evaluation& e = step.evaluation;
  LimitViolations broken;
  // Where the rig would rest if the stream stopped. Stroke and forces are checked on the command below (with
  // its values); dynamic mode checks tensions and conditioning at the dynamic pose instead.
  for (const LimitViolation& v : rest.violations) {
    const bool on_command = v.limit == Limit::stroke_min || v.limit == Limit::stroke_max ||
                            v.limit == Limit::force_min || v.limit == Limit::force_max;
    const bool static_only = v.limit == Limit::below_base || v.limit == Limit::unstable;
    if ((options_.mode == IkMode::quasi_static && !on_command) || static_only) broken.push_back(v);
  }
  check_command(mech, e, broken);
  if (options_.mode == IkMode::dynamic) {
    // The pose the command is for; the platform's inertia enters the cable balance as a d'Alembert load.
    const OrientationState& s = step.track.state;
    const Pose pose{.r_world = setpoint.centroid.position,
                    .A_world_platform = s.q_world_platform.normalized().toRotationMatrix()};
    const Mat3& inertia = mech.platform.inertia_body;
    const Vec3& w = s.omega_platform;
    Wrench dalembert = static_load(model);
    dalembert.force -= (mech.platform.mass + model.payload_mass) * setpoint.centroid.acceleration;
    dalembert.moment -= pose.A_world_platform * (inertia * e.omega_dot_platform + w.cross(inertia * w));
    check_tensions(mech, cable_tensions(mech, pose, e.force, dalembert), broken);
    check_conditioning(mech, condition_number(mech, pose), broken);
  }
  if (!(e.force.allFinite() && e.length_commanded.allFinite() && e.length_commanded_rate.allFinite()))
    broken.push_back({.limit = Limit::not_finite, .quantity = Quantity::length_commanded});
  std::vector<Violation> out;
  out.reserve(broken.size());
  for (const LimitViolation& v : broken) out.push_back({reason_of(v.limit), describe(v)});
  return out;
}

bool SetpointIk::is_repeat(const SetpointInput& setpoint) const {
  if (!track_ || after_rejection_) return false;
  const CentroidSample& last = track_->last_point.centroid;
  return setpoint.stamp_ns == track_->last_ns && setpoint.goal_id == track_->goal_id &&
         setpoint.payload_mass == track_->payload_mass && setpoint.centroid.position == last.position &&
         setpoint.centroid.velocity == last.velocity && setpoint.centroid.acceleration == last.acceleration;
}

void SetpointIk::decide_report(const SetpointInput& setpoint, SetpointAnswer& out) {
  // The verdict as far as a listener cares: the reason, and for an acceptance whether the valve saturates.
  std::string verdict = to_string(out.reason);
  if (out.accepted() && out.evaluation.saturated) verdict += "+saturated";
  const bool periodic_due = setpoint.stamp_ns < last_report_ns_ ||
                            static_cast<double>(setpoint.stamp_ns - last_report_ns_) * 1e-9 >= options_.report_period;
  out.report = !out.accepted() || out.restarted || out.first_of_goal || last_verdict_ != verdict || periodic_due;
  if (out.repeated) out.report = false;  // its status went out with the first answer
  if (out.report) last_report_ns_ = setpoint.stamp_ns;
  last_verdict_ = std::move(verdict);
}

}  // namespace tt::ik
