#pragma once
// The rig's limits (Mechanism::actuator, cable_tension_min, condition_number_max) checked in one place for
// every caller: the workspace check, the planner's path check and the IK service. A check appends typed
// violations (which limit, which member, the value and the bound); text is made from them only at the edge,
// for people (describe) and for the names of ttctl's JSON contract (name).

#include <string>
#include <vector>

#include "tt/core/mechanism.hpp"
#include "tt/core/statics.hpp"

namespace tt {

enum class Limit {
  no_equilibrium,    ///< statics did not converge: nothing else was checked
  below_base,        ///< centroid at or below the base plane (a mirror solution, not a pose of the rig)
  stroke_min,        ///< a length below actuator.length_min
  stroke_max,        ///< a length above actuator.length_max
  speed_max,         ///< |dl/dt| above actuator.speed_max
  acceleration_max,  ///< |d2l/dt2| above actuator.acceleration_max
  force_min,         ///< a force below actuator.force_min, or <= 0 (the strut would pull)
  force_max,         ///< a force above actuator.force_max
  cable_slack,       ///< a cable tension <= max(cable_tension_min, 0)
  unstable,          ///< the reduced stiffness on the fixed-length manifold is not positive definite
  singular,          ///< condition number of dl/dr above condition_number_max
  not_finite,        ///< NaN or infinity where a number was checked
};

/// The quantity a violation was found on, for the text of describe().
enum class Quantity {
  none,
  centroid,                ///< r [m]
  length,                  ///< l_i at the pose [m]
  length_commanded,        ///< l_cmd,i [m]
  length_rate,             ///< dl_i/dt [m/s]
  length_rate_commanded,   ///< dl_cmd,i/dt [m/s]
  length_acceleration,     ///< d2l_i/dt2 [m/s^2]
  force,                   ///< actuator force, compression + [N]
  tension,                 ///< top-cable tension [N]
  condition_number,        ///< of dl/dr [-]
};

struct LimitViolation {
  Limit limit{Limit::not_finite};
  Quantity quantity{Quantity::none};
  int index{-1};      ///< actuator or cable 0..2; -1 when the limit is not about one member
  double value{0.0};  ///< the value checked, in the quantity's unit
  double bound{0.0};  ///< the limit it broke, same unit
};

using LimitViolations = std::vector<LimitViolation>;

/// Lengths against [length_min, length_max]: stroke_min then stroke_max per member.
void check_stroke(const Mechanism& mechanism, Quantity quantity, const Vec3& length, LimitViolations& out);
/// |rate| against speed_max.
void check_speed(const Mechanism& mechanism, Quantity quantity, const Vec3& rate, LimitViolations& out);
/// |acceleration| against acceleration_max.
void check_acceleration(const Mechanism& mechanism, const Vec3& acceleration, LimitViolations& out);
/// Forces against force_min (and > 0) then force_max, per member.
void check_forces(const Mechanism& mechanism, const Vec3& force, LimitViolations& out);
/// Tensions against max(cable_tension_min, 0).
void check_tensions(const Mechanism& mechanism, const Vec3& tension, LimitViolations& out);
/// Condition number of the actuator Jacobian dl/dr at the pose (infinity at a singularity).
[[nodiscard]] double condition_number(const Mechanism& mechanism, const Pose& pose);
/// condition_number against condition_number_max.
void check_conditioning(const Mechanism& mechanism, double condition_number, LimitViolations& out);

/// The violation's name as ttctl kinematics reports it: "stroke_max[1]", "force_min[0]", "cable_slack[2]",
/// "unstable", "singular", "no_equilibrium", "below_base", "speed_max[0]", "acceleration_max[2]", "not_finite".
[[nodiscard]] std::string name(const LimitViolation& violation);
[[nodiscard]] const char* to_string(Limit limit);
[[nodiscard]] const char* to_string(Quantity quantity);
/// For people: "length_commanded[1] = 1.20312 m > length_max 1.20000 m".
[[nodiscard]] std::string describe(const LimitViolation& violation);
/// The names of all violations, joined by `separator`.
[[nodiscard]] std::string names(const LimitViolations& violations, const char* separator = ", ");

}  // namespace tt
