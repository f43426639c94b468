// tt-twin --offline as a user runs it: an independent scenario (mass, inertia, damping, servo gains, start pose
// and commands unlike any reference file) is run through the executable and compared line by line with a
// second, independent integration written here (rotation matrix and world-frame angular momentum as states,
// classical RK4 with a fixed small step); malformed scenarios exit non-zero naming what is wrong.
// Usage: tt_twin_offline_test /path/to/tt-twin  (passed by CTest)

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>
#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

std::string tt_twin;  // from argv

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("tt_twin_offline_test_" + std::to_string(::getpid()) + "_" + name);
}

int run(const std::string& args, const std::filesystem::path& stderr_file) {
  const std::string cmd = "'" + tt_twin + "' " + args + " 2>'" + stderr_file.string() + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---- the independent oracle: servo actuators, springs with dampers, no gravity.
struct Rig {
  double d{0.2}, D{0.5}, k{100.0}, c{0.0}, mass{0.0}, k_a{0.0}, c_a{0.0};
  Mat3 inertia{Mat3::Identity()};
  std::vector<double> t_knots;
  std::vector<Vec3> l_knots;

  Vec3 base(int i) const {
    const double g = 2.0 * M_PI * i / 3.0;
    return D * Vec3(std::cos(g), std::sin(g), 0.0);
  }
  Vec3 local(int i) const {
    const double g = 2.0 * M_PI * i / 3.0 + M_PI / 6.0;
    return d * Vec3(std::cos(g), std::sin(g), 0.0);
  }
  Vec3 command(double t) const {
    if (t <= t_knots.front()) return l_knots.front();
    for (std::size_t j = 1; j < t_knots.size(); ++j)
      if (t < t_knots[j]) {
        const double s = (t - t_knots[j - 1]) / (t_knots[j] - t_knots[j - 1]);
        return (1.0 - s) * l_knots[j - 1] + s * l_knots[j];
      }
    return l_knots.back();
  }
};

struct Y {
  Vec3 r, v, L;  // L: angular momentum about the centroid, world frame
  Mat3 R;
};

Y derivative(const Rig& rig, double t, const Y& y) {
  const Mat3 inertia_world = y.R * rig.inertia * y.R.transpose();
  const Vec3 w = inertia_world.ldlt().solve(y.L);
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  const Vec3 lc = rig.command(t);
  std::array<Vec3, 3> p, pd, arm;
  for (int i = 0; i < 3; ++i) {
    arm[i] = y.R * rig.local(i);
    p[i] = y.r + arm[i];
    pd[i] = y.v + w.cross(arm[i]);
  }
  for (int i = 0; i < 3; ++i) {
    const Vec3 s = p[i] - rig.base(i);  // spring i
    const Vec3 fs = -rig.k * s - rig.c * (s.normalized().dot(pd[i])) * s.normalized();
    force += fs;
    torque += arm[i].cross(fs);
    const int j = (i + 1) % 3;
    const Vec3 a = p[j] - rig.base(i);  // actuator i
    const Vec3 e = a.normalized();
    const double f = rig.k_a * (lc[i] - a.norm()) - rig.c_a * e.dot(pd[j]);
    force += f * e;
    torque += arm[j].cross(f * e);
  }
  Y dy;
  dy.r = y.v;
  dy.v = force / rig.mass;
  dy.L = torque;
  Mat3 W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  dy.R = W * y.R;
  return dy;
}

Y axpy(const Y& y, double h, const Y& k) { return {y.r + h * k.r, y.v + h * k.v, y.L + h * k.L, y.R + h * k.R}; }

Y rk4(const Rig& rig, double t, const Y& y, double h) {
  const Y k1 = derivative(rig, t, y);
  const Y k2 = derivative(rig, t + h / 2, axpy(y, h / 2, k1));
  const Y k3 = derivative(rig, t + h / 2, axpy(y, h / 2, k2));
  const Y k4 = derivative(rig, t + h, axpy(y, h, k3));
  Y out = y;
  out.r += h / 6 * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
  out.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  out.L += h / 6 * (k1.L + 2 * k2.L + 2 * k3.L + k4.L);
  out.R += h / 6 * (k1.R + 2 * k2.R + 2 * k3.R + k4.R);
  const Eigen::HouseholderQR<Mat3> qr(out.R);  // re-orthonormalise (the oracle's own choice)
  Mat3 Q = qr.householderQ();
  for (int c = 0; c < 3; ++c)
    if (Q.col(c).dot(out.R.col(c)) < 0) Q.col(c) = -Q.col(c);
  out.R = Q;
  return out;
}

const char* independent_scenario = R"({
  "description": "independent check: not a refdata case",
  "mechanism": {"d": 0.2, "D": 0.5, "k": 100.0},
  "platform": {"mass": 3.1, "inertia_body": [[0.021, 0.0, 0.0], [0.0, 0.026, 0.0], [0.0, 0.0, 0.043]]},
  "spring_damping": 1.3,
  "actuator": {"model": "servo", "k_a": 50000, "c_a": 300},
  "gravity": false,
  "initial": {"r": [0.03, -0.02, 0.5], "quat_wxyz": [0.9987502603949663, 0.04997916927067833, 0.0, 0.0],
              "v": [0.01, 0.02, -0.01], "omega_body": [0.1, -0.2, 0.3]},
  "commands": {"t": [0.0, 0.3, 0.6, 1.0], "l": [[0.85, 0.88, 0.86], [0.90, 0.86, 0.87], [0.84, 0.90, 0.88], [0.87, 0.87, 0.87]]},
  "duration": 1.2, "output_every": 0.05,
  "integrator": {"relative_tolerance": 1e-10, "absolute_tolerance_position": 1e-12, "absolute_tolerance_velocity": 1e-10}
})";

TEST(OfflineCli, IndependentScenarioMatchesAnIndependentIntegration) {
  const auto scenario = temp_path("independent.json");
  const auto out = temp_path("independent.jsonl");
  const auto err = temp_path("independent.err");
  std::ofstream(scenario) << independent_scenario;
  ASSERT_EQ(run("--offline '" + scenario.string() + "' --out '" + out.string() + "'", err), 0) << read(err);

  Rig rig;
  rig.c = 1.3;
  rig.mass = 3.1;
  rig.k_a = 5e4;
  rig.c_a = 300;
  rig.inertia = Vec3(0.021, 0.026, 0.043).asDiagonal();
  rig.t_knots = {0.0, 0.3, 0.6, 1.0};
  rig.l_knots = {{0.85, 0.88, 0.86}, {0.90, 0.86, 0.87}, {0.84, 0.90, 0.88}, {0.87, 0.87, 0.87}};
  const Eigen::Quaterniond q0(0.9987502603949663, 0.04997916927067833, 0.0, 0.0);
  Y y{Vec3(0.03, -0.02, 0.5), Vec3(0.01, 0.02, -0.01), Vec3::Zero(), q0.normalized().toRotationMatrix()};
  y.L = y.R * rig.inertia * Vec3(0.1, -0.2, 0.3);

  std::ifstream lines(out);
  std::string line;
  int count = 0;
  double t_oracle = 0.0, worst = 0.0;
  const double h = 1e-5;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    for (const char* key : {"t", "r", "quat_wxyz", "euler_zyx", "v", "omega_body", "l", "f", "tension", "energy"})
      ASSERT_TRUE(j.contains(key)) << key << " missing in line " << count;
    const double t = j["t"];
    while (t_oracle < t - 1e-12) {
      const double step = std::min(h, t - t_oracle);
      y = rk4(rig, t_oracle, y, step);
      t_oracle += step;
    }
    const Vec3 r(j["r"][0], j["r"][1], j["r"][2]);
    worst = std::max(worst, (r - y.r).norm());
    ++count;
  }
  EXPECT_EQ(count, 25);  // t = 0, 0.05, ..., 1.2
  EXPECT_LT(worst, 1e-6);
  std::printf("independent scenario: %d lines, max |r_twin - r_oracle| = %.2e m\n", count, worst);
  std::filesystem::remove(scenario);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
}

struct Malformed {
  const char* name;
  const char* text;
  const char* must_name;  // what the error message has to mention
};

class OfflineCliMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(OfflineCliMalformed, ExitsNonZeroNamingTheProblem) {
  const Malformed m = GetParam();
  const auto scenario = temp_path(std::string(m.name) + ".json");
  const auto err = temp_path(std::string(m.name) + ".err");
  std::ofstream(scenario) << m.text;
  const int code = run("--offline '" + scenario.string() + "' --out /dev/null", err);
  EXPECT_NE(code, 0);
  const std::string message = read(err);
  EXPECT_NE(message.find(m.must_name), std::string::npos) << message;
  std::filesystem::remove(scenario);
  std::filesystem::remove(err);
}



INSTANTIATE_TEST_SUITE_P(
    Cases, OfflineCliMalformed,
    ::testing::Values(
        Malformed{"not_json", "{ this is not json", "not valid JSON"},
        Malformed{"no_actuator", R"({"initial": {"equilibrium_at": [0,0,0.4]}, "commands": {"t":[0],"l":[[0.8,0.8,0.8]]}, "duration": 1})", "scenario.actuator"},
        Malformed{"bad_model", R"({"actuator": {"model": "pneumatic"}, )" "\"initial\": {\"equilibrium_at\": [0,0,0.4]}, \"commands\": {\"t\":[0],\"l\":[[0.8,0.8,0.8]]}, \"duration\": 1}", "pneumatic"},
        Malformed{"string_gain", R"({"actuator": {"model": "servo", "k_a": "stiff"}, )" "\"initial\": {\"equilibrium_at\": [0,0,0.4]}, \"commands\": {\"t\":[0],\"l\":[[0.8,0.8,0.8]]}, \"duration\": 1}", "scenario.actuator.k_a"},
        Malformed{"typo", R"({"actuator": {"model": "servo"}, "durration": 1, )" "\"initial\": {\"equilibrium_at\": [0,0,0.4]}, \"commands\": {\"t\":[0],\"l\":[[0.8,0.8,0.8]]}, \"duration\": 1}", "scenario.durration"},
        Malformed{"short_l", R"({"actuator": {"model": "servo"}, "initial": {"equilibrium_at": [0,0,0.4]}, "commands": {"t":[0, 1],"l":[[0.8,0.8]]}, "duration": 1})", "scenario.commands.l"},
        Malformed{"decreasing_t", R"({"actuator": {"model": "servo"}, "initial": {"equilibrium_at": [0,0,0.4]}, "commands": {"t":[0, 1, 0.5],"l":[[0.8,0.8,0.8],[0.8,0.8,0.8],[0.8,0.8,0.8]]}, "duration": 1})", "scenario.commands.t[2]"},
        Malformed{"bad_quat", R"({"actuator": {"model": "rigid"}, "initial": {"r": [0,0,0.4], "quat_wxyz": [2,0,0,0]}, "commands": {"t":[0],"l":[[0.8,0.8,0.8]]}, "duration": 1})", "scenario.initial.quat_wxyz"},
        Malformed{"bad_trajectory", R"({"actuator": {"model": "rigid"}, "initial": {"equilibrium_at": [0,0,0.4]}, "commands": {"trajectory": "eq33"}, "duration": 1})", "eq33"},
        Malformed{"negative_duration", R"({"actuator": {"model": "servo"}, "initial": {"equilibrium_at": [0,0,0.4]}, "commands": {"t":[0],"l":[[0.8,0.8,0.8]]}, "duration": -1})", "scenario.duration"},
        Malformed{"negative_mass", R"({"actuator": {"model": "servo"}, "platform": {"mass": -2}, )" "\"initial\": {\"equilibrium_at\": [0,0,0.4]}, \"commands\": {\"t\":[0],\"l\":[[0.8,0.8,0.8]]}, \"duration\": 1}", "scenario.platform.mass"}),
    [](const ::testing::TestParamInfo<Malformed>& param_info) { return std::string(param_info.param.name); });

TEST(OfflineCli, MissingScenarioFileExitsNonZero) {
  const auto err = temp_path("missing.err");
  EXPECT_NE(run("--offline /nonexistent/scenario.json", err), 0);
  EXPECT_NE(read(err).find("cannot open"), std::string::npos);
  std::filesystem::remove(err);
}

TEST(OfflineCli, TrajectoryScenarioWritesEveryFieldToStdout) {
  const auto scenario = temp_path("eq32.json");
  const auto err = temp_path("eq32.err");
  const auto out = temp_path("eq32.stdout");
  std::ofstream(scenario) << R"({"actuator": {"model": "hydraulic"}, "initial": {"equilibrium_at": [0, 0.1, 0.7]},
    "commands": {"trajectory": "eq32", "period": 2.0}, "duration": 0.2, "output_every": 0.1})";
  ASSERT_EQ(run("--offline '" + scenario.string() + "' >'" + out.string() + "'", err), 0) << read(err);
  std::ifstream lines(out);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j.contains("p_a") && j.contains("p_b"));
    ++count;
  }
  EXPECT_EQ(count, 3);

  std::filesystem::remove(scenario);
  std::filesystem::remove(err);
  std::filesystem::remove(out);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s /path/to/tt-twin\n", argv[0]);
    return 2;
  }
  tt_twin = argv[1];
  return RUN_ALL_TESTS();
}
