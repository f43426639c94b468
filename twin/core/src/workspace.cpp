#include "tt/core/workspace.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include <Eigen/SVD>

#include "tt/core/statics_jacobian.hpp"

namespace tt {
namespace {

std::string indexed(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

}  // namespace

WorkspaceVerdict check_equilibrium(const Mechanism& mechanism, const StaticsResult& statics) {
  WorkspaceVerdict out;
  out.statics = statics;
  if (!statics.converged) {
    out.violations.emplace_back("no_equilibrium");
    out.condition_number = std::numeric_limits<double>::infinity();
    return out;
  }
  // The mirror equilibria below the base plane solve the same equations but are not poses of the rig.
  if (!(statics.pose.r_world.z() > 0.0)) out.violations.emplace_back("below_base");
  const ActuatorLimits& lim = mechanism.actuator;
  const Loading& loading = statics.loading;
  for (int i = 0; i < 3; ++i) {
    if (loading.length(i) < lim.length_min) out.violations.push_back(indexed("stroke_min", i));
    if (loading.length(i) > lim.length_max) out.violations.push_back(indexed("stroke_max", i));
  }
  for (int i = 0; i < 3; ++i) {
    if (loading.force(i) < lim.force_min || !(loading.force(i) > 0.0)) {
      out.violations.push_back(indexed("force_min", i));
    }
    if (loading.force(i) > lim.force_max) out.violations.push_back(indexed("force_max", i));
  }
  for (int i = 0; i < 3; ++i) {
    if (!(loading.tension(i) > mechanism.cable_tension_min) || !(loading.tension(i) > 0.0)) {
      out.violations.push_back(indexed("cable_slack", i));
    }
  }
  if (!statics.stable) out.violations.emplace_back("unstable");
  const Vec3 singular_values =
      Eigen::JacobiSVD<Mat3>(actuator_jacobian(mechanism, statics.pose)).singularValues();
  out.condition_number = singular_values(2) > 0.0 ? singular_values(0) / singular_values(2)
                                                  : std::numeric_limits<double>::infinity();
  if (!(out.condition_number <= mechanism.condition_number_max)) out.violations.emplace_back("singular");
  out.ok = out.violations.empty();
  return out;
}

WorkspaceVerdict check_workspace(const Mechanism& mechanism, const Vec3& r_world, const Wrench& load) {
  if (!r_world.allFinite()) {
    WorkspaceVerdict out;
    out.violations.emplace_back("no_equilibrium");
    return out;
  }
  const bool unloaded = load.force.isZero(0.0) && load.moment.isZero(0.0);
  return check_equilibrium(mechanism,
                           unloaded ? unloaded_statics(mechanism, r_world) : inverse_statics(mechanism, r_world, load));
}

}  // namespace tt
