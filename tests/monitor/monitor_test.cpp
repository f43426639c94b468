// tt::monitor without DDS: the detector's persistence rule, thresholds learned from residual statistics, and
// the thresholds file (round trip and every way it can be bad).

#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "temp_file.hpp"
#include "tt/monitor/detector.hpp"
#include "tt/monitor/thresholds.hpp"

namespace tt::monitor {
namespace {

Thresholds unit_thresholds(int persistence) {
  Thresholds t;
  t.length = Vec3::Constant(1e-3);
  t.force = Vec3::Constant(2.0);
  t.position = 1e-3;
  t.persistence = persistence;
  return t;
}

Residual at(std::int64_t k, double force0 = 0.0) {
  Residual r;
  r.stamp_ns = k * 1'000'000;
  r.force[0] = force0;
  r.position = 0.0;
  return r;
}

TEST(Detector, RaisesAfterPersistenceSamplesOverAndClearsAfterAsManyUnder) {
  Detector d(unit_thresholds(3));
  EXPECT_TRUE(d.update(at(0, 5.0)).empty());
  EXPECT_TRUE(d.update(at(1, 0.0)).empty()) << "one sample over is noise";
  EXPECT_TRUE(d.update(at(2, -5.0)).empty());
  EXPECT_TRUE(d.update(at(3, -6.0)).empty());
  const std::vector<AlarmEvent> raised = d.update(at(4, 5.5));
  ASSERT_EQ(raised.size(), 1U);
  EXPECT_TRUE(raised[0].raised);
  EXPECT_EQ(raised[0].kind, AlarmKind::force_divergence);
  EXPECT_EQ(raised[0].member, 0);
  EXPECT_EQ(raised[0].since_ns, at(2).stamp_ns) << "since the first of the samples over";
  EXPECT_EQ(raised[0].stamp_ns, at(4).stamp_ns);
  EXPECT_DOUBLE_EQ(raised[0].threshold, 2.0);
  EXPECT_NE(raised[0].text.find("actuator 0"), std::string::npos) << raised[0].text;
  EXPECT_EQ(d.standing(), 1);
  EXPECT_TRUE(d.update(at(5, 9.0)).empty());
  EXPECT_TRUE(d.update(at(6, 0.0)).empty());
  EXPECT_TRUE(d.update(at(7, 0.0)).empty());
  const std::vector<AlarmEvent> cleared = d.update(at(8, 0.0));
  ASSERT_EQ(cleared.size(), 1U);
  EXPECT_FALSE(cleared[0].raised);
  EXPECT_DOUBLE_EQ(cleared[0].residual, 9.0) << "the worst while it stood";
  EXPECT_EQ(d.standing(), 0);
}

TEST(Detector, ANonFiniteResidualIsADivergenceNotAnAgreement) {
  Detector d(unit_thresholds(1));
  Residual r = at(0);
  r.length[2] = std::nan("");
  const std::vector<AlarmEvent> e = d.update(r);
  ASSERT_EQ(e.size(), 1U);
  EXPECT_EQ(e[0].kind, AlarmKind::length_divergence);
  EXPECT_EQ(e[0].member, 2);
}

TEST(Detector, PredictionLostIsRaisedOnceAndClearedWhenPredictionsComeBack) {
  Detector d(unit_thresholds(3));
  ASSERT_EQ(d.prediction(true, 10, "why").size(), 1U);
  EXPECT_TRUE(d.prediction(true, 20, "why").empty());
  const std::vector<AlarmEvent> back = d.prediction(false, 30, "");
  ASSERT_EQ(back.size(), 1U);
  EXPECT_FALSE(back[0].raised);
  EXPECT_EQ(back[0].since_ns, 10);
}

TEST(Thresholds, LearnedAsTheMarginTimesTheWorstHealthyResidualAndRefusedOnTooFewSamples) {
  ResidualStatistics s;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  Vec3 worst_force = Vec3::Zero();
  for (std::uint64_t k = 0; k < kMinimumLearningSamples - 1; ++k) {
    Residual r = at(static_cast<std::int64_t>(k));
    r.length = Vec3(noise(rng), noise(rng), noise(rng)) * 1e-5;
    r.force = Vec3(noise(rng), noise(rng), noise(rng));
    worst_force = worst_force.cwiseMax(r.force.cwiseAbs());
    s.add(r);
  }
  EXPECT_THROW((void)learn_thresholds(s, 2.0, 3), std::invalid_argument);
  s.add(at(5000));
  const Thresholds t = learn_thresholds(s, 2.0, 3);
  EXPECT_EQ(t.force, (2.0 * worst_force).eval());
  EXPECT_NEAR(s.rms_force()[1], 1.0, 0.1) << "unit normal noise";
  EXPECT_DOUBLE_EQ(t.position, 0.0) << "only 1 sample had a position";
  EXPECT_THROW((void)learn_thresholds(s, 0.5, 3), std::invalid_argument);
  EXPECT_THROW((void)learn_thresholds(s, 2.0, 0), std::invalid_argument);
}

TEST(Thresholds, FileRoundTripsAndEveryBadFileIsRefusedByName) {
  const tt::test::TempFile file("monitor-thresholds", ".json");
  const std::filesystem::path& path = file.path();
  Thresholds t = unit_thresholds(4);
  t.margin = 2.0;
  t.learned.samples = 1234;
  save_thresholds(path, t, "test");
  const Thresholds back = load_thresholds(path);
  EXPECT_EQ(back.length, t.length);
  EXPECT_EQ(back.force, t.force);
  EXPECT_DOUBLE_EQ(back.position, t.position);
  EXPECT_EQ(back.persistence, 4);
  EXPECT_EQ(back.learned.samples, 1234U);

  const auto refused = [&](const std::string& text, const std::string& why) {
    std::ofstream(path) << text;
    try {
      (void)load_thresholds(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused("{", "parse");
  refused(R"({"length": [1, 1], "force": [1, 1, 1], "position": 0, "persistence": 3})", "length");
  refused(R"({"length": [1, 1, 0], "force": [1, 1, 1], "position": 0, "persistence": 3})", "length");
  refused(R"({"length": [1, 1, 1], "force": [1, -1, 1], "position": 0, "persistence": 3})", "force");
  refused(R"({"length": [1, 1, 1], "force": [1, 1, 1], "position": 0, "persistence": 0})", "persistence");
  refused(R"({"length": [1, 1, 1], "force": [1, 1, 1], "persistence": 3})", "position");
  EXPECT_THROW((void)load_thresholds(path.string() + ".missing"), std::runtime_error);
}

}  // namespace
}  // namespace tt::monitor
