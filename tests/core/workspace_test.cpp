// The workspace check: every limit is checked and every violation named.

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "tt/core/workspace.hpp"

namespace tt {
namespace {

// By the name ttctl reports ("stroke_max[1]"), which is the violation's limit and member.
bool has(const WorkspaceVerdict& v, const std::string& wanted) {
  return std::any_of(v.violations.begin(), v.violations.end(),
                     [&](const LimitViolation& x) { return name(x) == wanted; });
}

std::string list(const WorkspaceVerdict& v) { return names(v.violations, " "); }

TEST(Workspace, HomePoseIsInsideEveryLimit) {
  const WorkspaceVerdict v = check_workspace(paper_mechanism(), Vec3(0, 0, 0.4));
  EXPECT_TRUE(v.ok) << list(v);
  EXPECT_TRUE(v.violations.empty());
  EXPECT_GT(v.condition_number, 1.0);
  EXPECT_LT(v.condition_number, 10.0);
  const WorkspaceVerdict g = check_workspace(paper_mechanism(), Vec3(0, 0, 0.4), Wrench{Vec3(0, 0, -19.62), Vec3::Zero()});
  EXPECT_TRUE(g.ok) << list(g);
}

TEST(Workspace, PaperTrajectoryCentroidsAreInsideTheStroke) {
  // Eq. 31 spans 0.554-1.058 m (PHYSICS.md §5), inside the rig's 0.50-1.20 m.
  const Mechanism m = paper_mechanism();
  for (double t = 0.0; t < 1.0; t += 0.01) {
    const Vec3 r(0.2 * std::cos(2 * M_PI * t) + 0.1 * std::sin(2 * M_PI * t),
                 0.1 * std::cos(2 * M_PI * t) + 0.2 * std::sin(2 * M_PI * t), 0.4);
    const WorkspaceVerdict v = check_workspace(m, r);
    EXPECT_TRUE(v.ok) << "t=" << t << " " << list(v);
  }
}

TEST(Workspace, StrokeViolationsAreNamedPerActuator) {
  const Mechanism m = paper_mechanism();
  const Vec3 high(0, 0, 1.3);  // every actuator beyond 1.20 m
  const WorkspaceVerdict v = check_workspace(m, high);
  EXPECT_FALSE(v.ok);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(has(v, "stroke_max[" + std::to_string(i) + "]")) << list(v);
  const Loading ik = inverse_kinematics(m, Vec3(0, 0, 0.1));  // lengths about 0.69 m: inside
  EXPECT_GT(ik.length.minCoeff(), m.actuator.length_min);
  Mechanism tight = m;
  tight.actuator.length_min = 0.8;
  const WorkspaceVerdict low = check_workspace(tight, Vec3(0, 0, 0.4));  // lengths 0.789 m
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(has(low, "stroke_min[" + std::to_string(i) + "]")) << list(low);
  EXPECT_FALSE(has(low, "stroke_max[0]"));
}

// The violation is data, not text: which limit, which actuator, the value against the closed-form IK (eq. 30)
// and the bound it broke.
TEST(Workspace, ViolationsCarryTheValueAndTheBoundTheyBroke) {
  const Mechanism m = paper_mechanism();
  const Vec3 high(0, 0, 1.3);
  const Loading ik = inverse_kinematics(m, high);
  const WorkspaceVerdict v = check_workspace(m, high);
  int strokes = 0;
  for (const LimitViolation& x : v.violations) {
    if (x.limit != Limit::stroke_max) continue;
    ++strokes;
    ASSERT_GE(x.index, 0);
    ASSERT_LT(x.index, 3);
    EXPECT_EQ(x.quantity, Quantity::length);
    EXPECT_NEAR(x.value, ik.length[x.index], 1e-12);
    EXPECT_EQ(x.bound, m.actuator.length_max);
    EXPECT_GT(x.value, x.bound);
    EXPECT_NE(describe(x).find("> length_max"), std::string::npos) << describe(x);
  }
  EXPECT_EQ(strokes, 3);
}

TEST(Workspace, UpwardLoadBeyondThreeKZNamesForceMin) {
  const Mechanism m = paper_mechanism();
  const WorkspaceVerdict v = check_workspace(m, Vec3(0, 0, 0.4), Wrench{Vec3(0, 0, 125.0), Vec3::Zero()});
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(has(v, "force_min[" + std::to_string(i) + "]")) << list(v);
  // force_min = 1 N keeps a margin: 119.5 N up leaves f = 0.5*... below 1 N on every strut.
  const WorkspaceVerdict margin = check_workspace(m, Vec3(0, 0, 0.4), Wrench{Vec3(0, 0, 119.9), Vec3::Zero()});
  EXPECT_GT(margin.statics.loading.force.minCoeff(), 0.0);
  EXPECT_LT(margin.statics.loading.force.maxCoeff(), m.actuator.force_min);
  EXPECT_TRUE(has(margin, "force_min[0]")) << list(margin);
}

TEST(Workspace, ForceMaxIsNamed) {
  Mechanism m = paper_mechanism();
  m.actuator.force_max = 80.0;  // unloaded f = k l = 79 N at z = 0.4, 100 N at z = 0.7
  const WorkspaceVerdict v = check_workspace(m, Vec3(0, 0, 0.7));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(has(v, "force_max[" + std::to_string(i) + "]")) << list(v);
}

TEST(Workspace, LateralLoadSlackensTheNamedCable) {
  // refdata limits "+x" 135.5 N: f_2 < 0 and T_2 < 0.
  const WorkspaceVerdict v =
      check_workspace(paper_mechanism(), Vec3(0, 0, 0.4), Wrench{Vec3(135.5, 0, 0), Vec3::Zero()});
  EXPECT_TRUE(has(v, "cable_slack[2]")) << list(v);
  EXPECT_TRUE(has(v, "force_min[2]")) << list(v);
  EXPECT_FALSE(has(v, "cable_slack[0]"));
  EXPECT_FALSE(has(v, "unstable"));
}

TEST(Workspace, NearTheBasePlaneIsSingular) {
  const WorkspaceVerdict v = check_workspace(paper_mechanism(), Vec3(0, 0, 1e-4));
  EXPECT_GT(v.condition_number, paper_mechanism().condition_number_max);
  EXPECT_TRUE(has(v, "singular")) << list(v);
}

TEST(Workspace, MirrorPoseBelowTheBaseIsNamed) {
  const Mechanism m = paper_mechanism();
  const WorkspaceVerdict v = check_workspace(m, Vec3(0.05, 0.0, -0.4));
  EXPECT_TRUE(has(v, "below_base")) << list(v);
  EXPECT_FALSE(has(check_workspace(m, Vec3(0.05, 0.0, 0.4)), "below_base"));
}

TEST(Workspace, UnstableAndUnconvergedEquilibriaAreNamed) {
  const Mechanism m = paper_mechanism();
  StaticsResult s = unloaded_statics(m, Vec3(0, 0, 0.4));
  s.stable = false;
  EXPECT_TRUE(has(check_equilibrium(m, s), "unstable"));
  s.converged = false;
  const WorkspaceVerdict none = check_equilibrium(m, s);
  EXPECT_FALSE(none.ok);
  ASSERT_EQ(none.violations.size(), 1u);
  EXPECT_EQ(none.violations[0].limit, Limit::no_equilibrium);
  EXPECT_TRUE(has(check_workspace(m, Vec3(NAN, 0, 0.4)), "no_equilibrium"));
}

}  // namespace
}  // namespace tt
