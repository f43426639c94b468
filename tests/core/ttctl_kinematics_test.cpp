// `ttctl kinematics` end to end: lines piped through the real binary (TTCTL_PATH), answers checked against
// refdata, against closed forms computed here for other geometries and loads, and against bad input.

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "refdata.hpp"

namespace {

using nlohmann::json;
using tt::Vec3;
using tt::test::vec3;

constexpr double kG = 9.81;

struct CliRun {
  int status{-1};
  std::vector<json> answers;
  std::string stdout_text;
};

// Writes the lines to a file, runs `ttctl <args> < in > out`, and parses every output line.
CliRun run_ttctl(const std::vector<std::string>& lines, const std::string& args = "kinematics") {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("tt-ttctl-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::create_directories(dir);
  {
    std::ofstream in(dir / "in.jsonl");
    for (const auto& l : lines) in << l << '\n';
  }
  const std::string cmd = std::string("\"") + TTCTL_PATH + "\" " + args + " < \"" + (dir / "in.jsonl").string() +
                          "\" > \"" + (dir / "out.jsonl").string() + "\" 2> \"" + (dir / "err.txt").string() + "\"";
  CliRun run;
  const int raw = std::system(cmd.c_str());
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream out(dir / "out.jsonl");
  std::stringstream all;
  all << out.rdbuf();
  run.stdout_text = all.str();
  std::istringstream split(run.stdout_text);
  for (std::string line; std::getline(split, line);) run.answers.push_back(json::parse(line));
  std::filesystem::remove_all(dir);
  return run;
}

std::string array_text(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.17g,%.17g,%.17g]", v(0), v(1), v(2));
  return buf;
}

double max_abs_diff(const json& a, const Vec3& b) { return (vec3(a) - b).cwiseAbs().maxCoeff(); }

TEST(TtctlKinematics, AnswersRefdataIkAndFkCasesInOrder) {
  const json ik = tt::test::load_refdata("ik_cases.json");
  const json fk = tt::test::load_refdata("fk_cases.json");
  std::vector<std::string> lines;
  std::vector<const json*> expected;
  for (const auto* set : {"random", "traj31", "traj32"}) {
    for (const auto& c : ik.at(set)) {
      lines.push_back(R"({"op":"ik","r":)" + c.at("r").dump() + "}");
      expected.push_back(&c);
    }
  }
  const std::size_t n_ik = lines.size();
  for (const auto& c : fk.at("cases")) lines.push_back(R"({"op":"fk","l":)" + c.at("l_p").dump() + "}");
  const CliRun run = run_ttctl(lines);
  ASSERT_EQ(run.status, 0);
  ASSERT_EQ(run.answers.size(), lines.size());
  for (std::size_t i = 0; i < n_ik; ++i) {
    const json& a = run.answers[i];
    ASSERT_TRUE(a.at("ok").get<bool>()) << a;
    EXPECT_LT(max_abs_diff(a.at("l"), vec3(expected[i]->at("l_p"))), 1e-12);
    EXPECT_LT(max_abs_diff(a.at("f"), vec3(expected[i]->at("f_act"))), 1e-10);
    EXPECT_LT(max_abs_diff(a.at("tension"), vec3(expected[i]->at("T_cable"))), 1e-9);
    EXPECT_LT(max_abs_diff(a.at("r"), vec3(expected[i]->at("r"))), 1e-15);
    EXPECT_LT(max_abs_diff(a.at("euler_zyx"), Vec3::Zero()), 1e-15);
    EXPECT_TRUE(a.at("within_limits").is_boolean());
    EXPECT_TRUE(a.at("violations").is_array());
  }
  for (std::size_t i = n_ik; i < lines.size(); ++i) {
    const json& a = run.answers[i];
    ASSERT_TRUE(a.at("ok").get<bool>()) << a;
    EXPECT_LT(max_abs_diff(a.at("r"), vec3(fk.at("cases")[i - n_ik].at("r"))), 1e-9);
  }
}

TEST(TtctlKinematics, OtherGeometryAgreesWithItsOwnClosedForm) {
  // A geometry not in refdata, typed out from eq. 30 here; and FK of those lengths back to the centroid.
  const double d = 0.13, D = 0.61, k = 240.0;
  const std::string geometry = R"("mechanism":{"d":0.13,"D":0.61,"k":240})";
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> centroids;
  std::vector<std::string> lines;
  for (int n = 0; n < 40; ++n) {
    centroids.emplace_back(0.25 * u(rng), 0.25 * u(rng), 0.55 + 0.3 * u(rng));
    lines.push_back(R"({"op":"ik","r":)" + array_text(centroids.back()) + "," + geometry + "}");
  }
  const CliRun first = run_ttctl(lines);
  ASSERT_EQ(first.answers.size(), lines.size());
  std::vector<std::string> fk_lines;
  for (std::size_t n = 0; n < centroids.size(); ++n) {
    const Vec3& r = centroids[n];
    Vec3 l;
    for (int i = 0; i < 3; ++i) {
      const double gi = 2.0 * std::numbers::pi * i / 3.0;
      const double gn = 2.0 * std::numbers::pi * ((i + 1) % 3) / 3.0 + std::numbers::pi / 6.0;
      l(i) = std::sqrt(r.squaredNorm() + d * d + D * D + std::sqrt(3.0) * d * D +
                       2 * d * (r.x() * std::cos(gn) + r.y() * std::sin(gn)) -
                       2 * D * (r.x() * std::cos(gi) + r.y() * std::sin(gi)));
    }
    const json& a = first.answers[n];
    ASSERT_TRUE(a.at("ok").get<bool>()) << a;
    EXPECT_LT(max_abs_diff(a.at("l"), l), 1e-9);
    EXPECT_LT(max_abs_diff(a.at("f"), k * l), 1e-9 * k);
    EXPECT_LT(max_abs_diff(a.at("tension"), Vec3::Constant(k * D)), 1e-9);
    fk_lines.push_back(R"({"op":"fk","l":)" + array_text(l) + "," + geometry + "}");
  }
  const CliRun back = run_ttctl(fk_lines);
  ASSERT_EQ(back.answers.size(), fk_lines.size());
  for (std::size_t n = 0; n < centroids.size(); ++n) {
    ASSERT_TRUE(back.answers[n].at("ok").get<bool>()) << back.answers[n];
    EXPECT_LT(max_abs_diff(back.answers[n].at("r"), centroids[n]), 1e-9);
  }
}

TEST(TtctlKinematics, LoadedStaticsAgreeWithThePureTwistClosedForm) {
  // Axial gravity: tan psi = m g / (6 sqrt3 k z + sqrt3 m g), for a geometry and masses not in refdata.
  const double k = 180.0;
  std::vector<std::string> lines;
  std::vector<double> psi;
  for (double mass : {0.7, 3.0, 12.0}) {
    for (double z : {0.35, 0.65}) {
      lines.push_back(R"({"op":"ik","r":[0,0,)" + std::to_string(z) + R"(],"load":{"force":[0,0,)" +
                      std::to_string(-mass * kG) + R"(]},"mechanism":{"d":0.17,"D":0.55,"k":180}})");
      psi.push_back(std::atan(mass * kG / (6.0 * std::sqrt(3.0) * k * z + std::sqrt(3.0) * mass * kG)));
    }
  }
  const CliRun run = run_ttctl(lines);
  ASSERT_EQ(run.answers.size(), lines.size());
  std::vector<std::string> fk_lines;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& a = run.answers[i];
    ASSERT_TRUE(a.at("ok").get<bool>()) << a;
    EXPECT_NEAR(a.at("euler_zyx")[0].get<double>(), psi[i], 1e-9);
    EXPECT_NEAR(a.at("euler_zyx")[1].get<double>(), 0.0, 1e-12);
    // The loaded FK of the answered lengths under the same load returns the same centroid.
    const json request = json::parse(lines[i]);
    fk_lines.push_back(R"({"op":"fk","l":)" + array_text(vec3(a.at("l"))) + R"(,"load":)" +
                       request.at("load").dump() + R"(,"mechanism":)" + request.at("mechanism").dump() + "}");
  }
  const CliRun back = run_ttctl(fk_lines);
  ASSERT_EQ(back.answers.size(), fk_lines.size());
  for (std::size_t i = 0; i < fk_lines.size(); ++i) {
    ASSERT_TRUE(back.answers[i].at("ok").get<bool>()) << back.answers[i];
    EXPECT_LT(max_abs_diff(back.answers[i].at("r"), vec3(json::parse(lines[i]).at("r"))), 1e-7);
    EXPECT_LT(max_abs_diff(back.answers[i].at("f"), vec3(run.answers[i].at("f"))), 1e-7);
  }
}

TEST(TtctlKinematics, LoadedRefdataCasesMatchToTheirTolerance) {
  const json file = tt::test::load_refdata("statics_load_cases.json");
  std::vector<std::string> lines;
  for (const auto& c : file.at("inverse")) {
    lines.push_back(R"({"op":"ik","r":)" + c.at("r").dump() + R"(,"load":{"force":)" + c.at("F").dump() +
                    R"(,"moment":)" + c.at("M").dump() + "}}");
  }
  const CliRun run = run_ttctl(lines);
  ASSERT_EQ(run.answers.size(), lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& c = file.at("inverse")[i];
    const json& a = run.answers[i];
    ASSERT_TRUE(a.at("ok").get<bool>()) << a;
    EXPECT_LT(max_abs_diff(a.at("euler_zyx"), vec3(c.at("euler"))), 1e-8) << lines[i];
    EXPECT_LT(max_abs_diff(a.at("f"), vec3(c.at("f_act"))), 1e-6) << lines[i];
  }
}

TEST(TtctlKinematics, EveryBadLineIsRefusedAndLaterLinesAreAnswered) {
  const std::vector<std::string> bad = {
      "not json",
      "",
      "[1,2,3]",
      R"({"op":"ik","r":[NaN,0,0.4]})",
      R"({"op":"ik","r":[1e999,0,0.4]})",
      R"({"op":"ik","r":[0,0,-1e999]})",
      R"({"op":"ik","r":[0,0]})",
      R"({"op":"ik","r":[0,0,0.4,1]})",
      R"({"op":"ik","r":["0",0,0.4]})",
      R"({"op":"ik","r":{"x":0}})",
      R"({"op":"ik"})",
      R"({"op":"fly","r":[0,0,0.4]})",
      R"({"r":[0,0,0.4]})",
      R"({"op":7,"r":[0,0,0.4]})",
      R"({"op":"fk","l":[0.2,0.2,0.2]})",
      R"({"op":"fk","l":[1.5,0.4,0.4]})",
      R"({"op":"fk","l":[-0.8,0.8,0.8]})",
      R"({"op":"fk","l":[0.8,0.8]})",
      R"({"op":"ik","r":[0,0,0.4],"load":{"force":[0,0]}})",
      R"({"op":"ik","r":[0,0,0.4],"load":{"force":[0,0,null]}})",
      R"({"op":"ik","r":[0,0,0.4],"load":{"torque":[0,0,1]}})",
      R"({"op":"ik","r":[0,0,0.4],"load":[0,0,1]})",
      R"({"op":"ik","r":[0,0,0.4],"mechanism":{"d":-0.2}})",
      R"({"op":"ik","r":[0,0,0.4],"mechanism":{"k":"stiff"}})",
      R"({"op":"ik","r":[0,0,0.4],"mechanism":{"mass":3}})",
      R"({"op":"fk","l":[0.7657826378641217,1.084254993682092,0.9460884221318729],"load":{"force":[0,0,-196.2]}})",
      R"({"op":"ik","r":[0,0,0.4],"extra":1})",
      R"({"op":"ik","r":[0,0,0.4])",
  };
  const std::string good = R"({"op":"ik","r":[0,0,0.4]})";
  std::vector<std::string> lines;
  for (const auto& b : bad) {
    lines.push_back(b);
    lines.push_back(good);
  }
  const CliRun run = run_ttctl(lines);
  EXPECT_EQ(run.status, 0);
  ASSERT_EQ(run.answers.size(), lines.size()) << run.stdout_text;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const json& refused = run.answers[2 * i];
    EXPECT_FALSE(refused.at("ok").get<bool>()) << bad[i] << " -> " << refused;
    EXPECT_TRUE(refused.at("error").is_string() && !refused.at("error").get<std::string>().empty()) << bad[i];
    const json& answered = run.answers[2 * i + 1];
    ASSERT_TRUE(answered.at("ok").get<bool>()) << "after " << bad[i];
    EXPECT_NEAR(answered.at("l")[0].get<double>(), 0.7894333922231106, 1e-15);
  }
}

TEST(TtctlKinematics, OutOfStrokePoseIsAnsweredAndFlagged) {
  const CliRun run = run_ttctl({R"({"op":"ik","r":[0,0,1.3],"id":"high"})", R"({"op":"ik","r":[0,0,0.4]})"});
  ASSERT_EQ(run.answers.size(), 2u);
  const json& a = run.answers[0];
  ASSERT_TRUE(a.at("ok").get<bool>());
  EXPECT_EQ(a.at("id"), "high");
  EXPECT_FALSE(a.at("within_limits").get<bool>());
  EXPECT_EQ(a.at("violations"), json::array({"stroke_max[0]", "stroke_max[1]", "stroke_max[2]"}));
  EXPECT_GT(a.at("l")[0].get<double>(), 1.2);
  EXPECT_TRUE(run.answers[1].at("within_limits").get<bool>());
  EXPECT_TRUE(run.answers[1].at("violations").empty());
}

TEST(TtctlKinematics, MechanismFileOptionAndHelp) {
  const std::string file = std::string(TT_SOURCE_DIR) + "/deploy/mechanism/paper_rig.json";
  const CliRun run = run_ttctl({R"({"op":"ik","r":[0,0,0.4]})"}, "kinematics --mechanism \"" + file + "\"");
  EXPECT_EQ(run.status, 0);
  ASSERT_EQ(run.answers.size(), 1u);
  EXPECT_TRUE(run.answers[0].at("ok").get<bool>());
  EXPECT_NE(run_ttctl({}, "kinematics --mechanism /nonexistent.json").status, 0);
  EXPECT_NE(run_ttctl({}, "kinematics --bogus").status, 0);
  EXPECT_NE(run_ttctl({}, "no-such-subcommand").status, 0);
  const auto help_text = [](const std::string& args) {
    const std::string cmd = std::string("\"") + TTCTL_PATH + "\" " + args;
    std::FILE* p = ::popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 256> buf{};
    while (p != nullptr && std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
    const int status = p != nullptr ? ::pclose(p) : -1;
    return std::pair{status, out};
  };
  const auto [kin_status, kin_help] = help_text("kinematics --help");
  EXPECT_EQ(kin_status, 0);
  EXPECT_NE(kin_help.find("usage: ttctl kinematics"), std::string::npos);
  const auto [status, help] = help_text("--help");
  EXPECT_EQ(status, 0);
  EXPECT_NE(help.find("kinematics"), std::string::npos);
}

}  // namespace
