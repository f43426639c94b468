#include "tt/feedforward/setpoint_ik.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/SVD>

#include "tt/core/statics_jacobian.hpp"
#include "tt/core/workspace.hpp"

namespace tt::feedforward {
namespace {

struct Violation {
  IkReason reason;
  std::string text;
};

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

// check_workspace's violation names ("stroke_max[1]", "unstable", ...) as IkReasons.
IkReason reason_of_workspace_violation(const std::string& name) {
  if (name == "no_equilibrium") return IkReason::no_equilibrium;
  if (name == "below_base" || name.rfind("stroke_", 0) == 0) return IkReason::out_of_stroke;
  if (name.rfind("force_min", 0) == 0) return IkReason::actuator_pulls;
  if (name.rfind("force_max", 0) == 0) return IkReason::force_limit;
  if (name.rfind("cable_slack", 0) == 0) return IkReason::cable_slack;
  if (name == "unstable") return IkReason::unstable;
  if (name == "singular") return IkReason::near_singularity;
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

double condition_number(const Mechanism& mech, const Pose& pose) {
  const Vec3 sv = Eigen::JacobiSVD<Mat3>(actuator_jacobian(mech, pose)).singularValues();
  return sv(2) > 0.0 ? sv(0) / sv(2) : std::numeric_limits<double>::infinity();
}

// The limits of the command itself (lengths, rates, accelerations, forces), wherever its pose came from.
void check_command(const Mechanism& mech, const Evaluation& e, std::vector<Violation>& out) {
  const ActuatorLimits& lim = mech.actuator;
  for (int i = 0; i < 3; ++i) {
    const auto stroke = [&](const char* what, double l) {
      if (l < lim.length_min)
        out.push_back({IkReason::out_of_stroke, format("%s[%d] = %.5f m < length_min %.5f m", what, i, l, lim.length_min)});
      if (l > lim.length_max)
        out.push_back({IkReason::out_of_stroke, format("%s[%d] = %.5f m > length_max %.5f m", what, i, l, lim.length_max)});
    };
    stroke("length", e.length[i]);
    stroke("length_commanded", e.length_commanded[i]);
  }
  for (int i = 0; i < 3; ++i) {
    const auto speed = [&](const char* what, double v) {
      if (std::abs(v) > lim.speed_max)
        out.push_back({IkReason::speed_limit, format("|%s[%d]| = %.4f m/s > speed_max %.4f m/s", what, i, std::abs(v), lim.speed_max)});
    };
    speed("length_rate", e.length_rate[i]);
    speed("length_rate_commanded", e.length_commanded_rate[i]);
    if (std::abs(e.length_acceleration[i]) > lim.acceleration_max)
      out.push_back({IkReason::speed_limit, format("|length_acceleration[%d]| = %.3f m/s^2 > acceleration_max %.3f m/s^2", i,
                                                   std::abs(e.length_acceleration[i]), lim.acceleration_max)});
  }
  for (int i = 0; i < 3; ++i) {
    const double f = e.force[i];
    if (!(f > 0.0) || f < lim.force_min)
      out.push_back({IkReason::actuator_pulls, format("force[%d] = %.3f N < force_min %.3f N (must push)", i, f, lim.force_min)});
    if (f > lim.force_max)
      out.push_back({IkReason::force_limit, format("force[%d] = %.3f N > force_max %.3f N", i, f, lim.force_max)});
  }
}

void check_tensions(const Mechanism& mech, const Vec3& tension, std::vector<Violation>& out) {
  for (int i = 0; i < 3; ++i) {
    if (!(tension[i] > mech.cable_tension_min) || !(tension[i] > 0.0))
      out.push_back({IkReason::cable_slack, format("cable tension[%d] = %.3f N <= cable_tension_min %.3f N", i,
                                                   tension[i], mech.cable_tension_min)});
  }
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
  const Mechanism& mech = model.mechanism;
  const Wrench load = static_load(model);
  std::vector<Violation> violations;

  // Where the rig would rest: it must exist and be stable whatever the mode (the rig holds the last command).
  const WorkspaceVerdict statics = check_workspace(mech, setpoint.centroid.position, load);
  for (const std::string& name : statics.violations) {
    const IkReason reason = reason_of_workspace_violation(name);
    if (reason == IkReason::no_equilibrium)
      return reject(reason, "no static equilibrium under the load at the setpoint's centroid");
    // Stroke and forces are checked on the command below (with the values in the text); dynamic mode checks
    // tensions and conditioning at the dynamic pose too.
    const bool on_command = reason == IkReason::out_of_stroke || reason == IkReason::actuator_pulls ||
                            reason == IkReason::force_limit;
    const bool static_only = name == "below_base" || reason == IkReason::unstable;
    if ((options_.mode == IkMode::quasi_static && !on_command) || static_only) {
      std::string text = name;
      if (reason == IkReason::near_singularity) text += format(" (condition number %.4g)", statics.condition_number);
      if (name == "below_base") text = "centroid at or below the base plane";
      if (reason == IkReason::unstable) text = "static equilibrium at the centroid is unstable";
      violations.push_back({reason, text});
    }
  }

  PathPoint point;
  point.centroid = setpoint.centroid;
  Evaluation e;
  std::optional<Track> next;
  if (options_.mode == IkMode::quasi_static) {
    out.first_of_goal = !track_ || track_->goal_id != setpoint.goal_id;
    next = Track{.goal_id = std::string(setpoint.goal_id), .t0_ns = setpoint.stamp_ns, .last_ns = setpoint.stamp_ns,
                 .payload_mass = setpoint.payload_mass, .last_point = point, .state = {},
                 .last_command = {}, .last_evaluation = {}};
    e = quasi_static(model, point);
  } else {
    std::string why;
    out.first_of_goal = !track_ || track_->goal_id != setpoint.goal_id;
    if (!track_) {
      why = after_rejection_ ? "after a rejected setpoint" : "first setpoint";
    } else if (out.first_of_goal && !options_.continue_across_goals) {
      why = "new goal";
    } else if (setpoint.stamp_ns <= track_->last_ns) {
      why = "stamp did not advance";
    } else if (static_cast<double>(setpoint.stamp_ns - track_->last_ns) * 1e-9 > options_.max_gap) {
      why = format("gap of %.4f s", static_cast<double>(setpoint.stamp_ns - track_->last_ns) * 1e-9);
    } else if (track_->payload_mass != setpoint.payload_mass) {
      why = "payload changed";
    } else if (out.first_of_goal) {
      why = discontinuity(track_->last_point.centroid, setpoint.centroid,
                          static_cast<double>(setpoint.stamp_ns - track_->last_ns) * 1e-9);
    }
    if (!why.empty()) {
      out.restarted = true;
      out.reason_text = "feed-forward started at rest (" + why + ")";
      point.time = 0.0;
      OrientationState state;
      try {
        state = equilibrium_state(model, point);
      } catch (const std::runtime_error& ex) {
        return reject(IkReason::no_equilibrium, ex.what());
      }
      e = evaluate(model, state, point);
      next = Track{.goal_id = std::string(setpoint.goal_id), .t0_ns = setpoint.stamp_ns, .last_ns = setpoint.stamp_ns,
                   .payload_mass = setpoint.payload_mass, .last_point = point, .state = state,
                   .last_command = {}, .last_evaluation = {}};
    } else {
      if (out.first_of_goal) {
        // The stream goes on without a gap, so does the platform's motion: keep its orientation state (a start
        // at rest would leave the rig's remaining orientation oscillation uncompensated) and re-base the time.
        track_->goal_id = std::string(setpoint.goal_id);
        track_->last_point.time = 0.0;
        track_->state.time = 0.0;
        track_->t0_ns = track_->last_ns;
        out.reason_text = "feed-forward continues from the previous goal's last setpoint";
      }
      point.time = static_cast<double>(setpoint.stamp_ns - track_->t0_ns) * 1e-9;
      const StepResult r = step(model, track_->state, track_->last_point, point, options_.max_step);
      e = r.evaluation;
      next = *track_;
      next->last_ns = setpoint.stamp_ns;
      next->last_point = point;
      next->state = r.state;
    }
  }
  out.evaluation = e;
  if (e.status != Status::ok) {
    return reject(reason_of_status(e.status), std::string("feed-forward failed: ") + to_string(e.status));
  }

  check_command(mech, e, violations);
  if (options_.mode == IkMode::dynamic) {
    // The pose the command is for; the platform's inertia enters the cable balance as a d'Alembert load.
    const OrientationState& s = next->state;
    const Pose pose{.r_world = setpoint.centroid.position, .A_world_platform = s.q_world_platform.normalized().toRotationMatrix()};
    const Mat3& inertia = mech.platform.inertia_body;
    const Vec3& w = s.omega_platform;
    Wrench dalembert = load;
    dalembert.force -= (mech.platform.mass + model.payload_mass) * setpoint.centroid.acceleration;
    dalembert.moment -= pose.A_world_platform * (inertia * e.omega_dot_platform + w.cross(inertia * w));
    check_tensions(mech, cable_tensions(mech, pose, e.force, dalembert), violations);
    const double cond = condition_number(mech, pose);
    if (!(cond <= mech.condition_number_max))
      violations.push_back({IkReason::near_singularity, format("condition number of dl/dr %.4g > %.4g", cond,
                                                               mech.condition_number_max)});
  }
  if (!(e.force.allFinite() && e.length_commanded.allFinite() && e.length_commanded_rate.allFinite()))
    violations.push_back({IkReason::not_finite, "non-finite command"});

  if (!violations.empty()) {
    std::stable_sort(violations.begin(), violations.end(),
                     [](const Violation& a, const Violation& b) { return priority(a.reason) < priority(b.reason); });
    std::string text = violations.front().text;
    for (std::size_t i = 1; i < violations.size(); ++i) text += "; " + violations[i].text;
    out.reason_text.clear();
    return reject(violations.front().reason, text);
  }

  if (e.saturated) {
    const double needed = e.spool_command.cwiseAbs().maxCoeff();
    if (!out.reason_text.empty()) out.reason_text += "; ";
    out.reason_text += format("hydraulic valve saturated (spool command %.3f of full)", needed);
  }
  out.command = IkCommand{.length_commanded = e.length_commanded,
                          .length_rate_commanded = e.length_commanded_rate,
                          .force_feedforward = e.force};
  next->last_command = *out.command;
  next->last_evaluation = e;
  track_ = std::move(next);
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

}  // namespace tt::feedforward
