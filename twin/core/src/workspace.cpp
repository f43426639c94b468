#include "tt/core/workspace.hpp"

#include <limits>

namespace tt {

WorkspaceVerdict check_equilibrium(const Mechanism& mechanism, const StaticsResult& statics) {
  WorkspaceVerdict out;
  out.statics = statics;
  if (!statics.converged) {
    out.violations.push_back({.limit = Limit::no_equilibrium});
    out.condition_number = std::numeric_limits<double>::infinity();
    return out;
  }
  // The mirror equilibria below the base plane solve the same equations but are not poses of the rig.
  if (!(statics.pose.r_world.z() > 0.0))
    out.violations.push_back({Limit::below_base, Quantity::centroid, -1, statics.pose.r_world.z(), 0.0});
  const Loading& loading = statics.loading;
  check_stroke(mechanism, Quantity::length, loading.length, out.violations);
  check_forces(mechanism, loading.force, out.violations);
  check_tensions(mechanism, loading.tension, out.violations);
  if (!statics.stable) out.violations.push_back({.limit = Limit::unstable});
  out.condition_number = condition_number(mechanism, statics.pose);
  check_conditioning(mechanism, out.condition_number, out.violations);
  out.ok = out.violations.empty();
  return out;
}

WorkspaceVerdict check_workspace(const Mechanism& mechanism, const Vec3& r_world, const Wrench& load) {
  if (!r_world.allFinite()) {
    WorkspaceVerdict out;
    out.violations.push_back({.limit = Limit::no_equilibrium, .quantity = Quantity::centroid});
    return out;
  }
  const bool unloaded = load.force.isZero(0.0) && load.moment.isZero(0.0);
  return check_equilibrium(mechanism,
                           unloaded ? unloaded_statics(mechanism, r_world) : inverse_statics(mechanism, r_world, load));
}

}  // namespace tt
