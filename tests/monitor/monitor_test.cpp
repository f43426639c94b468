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
  t.moving.length = Vec3::Constant(1e-3);
  t.moving.force = Vec3::Constant(2.0);
  t.moving.position = 1e-3;
  t.rest.length = Vec3::Constant(1e-5);
  t.rest.force = Vec3::Constant(0.5);
  t.rest.position = 1e-5;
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

TEST(Detector, AtRestTheRestBoundsApply) {
  Detector d(unit_thresholds(1));
  Residual r = at(0, 1.0);
  EXPECT_TRUE(d.update(r).empty()) << "1 N is under the moving bound";
  r.at_rest = true;
  r.stamp_ns = 1;
  const std::vector<AlarmEvent> e = d.update(r);
  ASSERT_EQ(e.size(), 1U) << "and over the rest bound";
  EXPECT_DOUBLE_EQ(e[0].threshold, 0.5);
}

TEST(RestTracker, AtRestOnlyAfterTheHoldTimeStill) {
  RestTracker rest(1e-3, 0.5);
  EXPECT_FALSE(rest.update(0, Vec3::Zero()));
  EXPECT_FALSE(rest.update(400'000'000, Vec3::Zero()));
  EXPECT_TRUE(rest.update(500'000'000, Vec3::Constant(5e-4)));
  EXPECT_FALSE(rest.update(600'000'000, Vec3(0, 2e-3, 0))) << "a move resets it";
  EXPECT_FALSE(rest.update(700'000'000, Vec3::Zero()));
  EXPECT_FALSE(rest.update(800'000'000, Vec3::Constant(std::nan(""))));
}

TEST(MeanFilter, IsTheMeanOfTheLastWindowOfOneClassAndRestartsWhenTheClassChanges) {
  MeanFilter mean(4);
  std::optional<Residual> m;
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(mean.update(at(k, 1.0 * k)));
  m = mean.update(at(3, 3.0));
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->force[0], 1.5) << "(0 + 1 + 2 + 3) / 4";
  EXPECT_DOUBLE_EQ(*m->position, 0.0);
  m = mean.update(at(4, 10.0));
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->force[0], 4.0) << "(1 + 2 + 3 + 10) / 4";
  EXPECT_EQ(m->stamp_ns, at(4).stamp_ns);
  Residual still = at(5, 100.0);
  still.at_rest = true;
  EXPECT_FALSE(mean.update(still)) << "a new class starts a new window";
  Residual no_pose = at(6);
  no_pose.position.reset();
  MeanFilter pose(1);
  EXPECT_FALSE(pose.update(no_pose)->position);
}

TEST(Detector, AMeanOverItsBoundRaisesAnAlarmThatSaysItIsAMean) {
  Thresholds t = unit_thresholds(1);
  t.mean_window = 4;
  t.mean_persistence = 2;
  t.moving_mean.length = Vec3::Constant(1e-4);
  t.moving_mean.force = Vec3::Constant(0.5);
  t.moving_mean.position = 1e-4;
  t.rest_mean = t.moving_mean;
  Detector d(t);
  EXPECT_TRUE(d.update_mean(at(0, 0.8)).empty()) << "mean_persistence 2";
  const std::vector<AlarmEvent> e = d.update_mean(at(1, 0.8));
  ASSERT_EQ(e.size(), 1U);
  EXPECT_NE(e[0].text.find("mean of 4 samples"), std::string::npos) << e[0].text;
  EXPECT_TRUE(d.update(at(0, 0.8)).empty()) << "the sample itself is under its bound";
  Thresholds none = unit_thresholds(1);
  EXPECT_TRUE(Detector(none).update_mean(at(0, 100.0)).empty()) << "mean_window 0: means are not checked";
}

TEST(Thresholds, LearnedPerClassAsTheMarginTimesTheWorstHealthyResidualAndRefusedOnTooFewSamples) {
  HealthyRun run;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  Vec3 worst_force = Vec3::Zero();
  for (std::uint64_t k = 0; k < kMinimumLearningSamples - 1; ++k) {
    Residual r = at(static_cast<std::int64_t>(k));
    r.length = Vec3(noise(rng), noise(rng), noise(rng)) * 1e-5;
    r.force = Vec3(noise(rng), noise(rng), noise(rng));
    worst_force = worst_force.cwiseMax(r.force.cwiseAbs());
    run.add(r);
  }
  EXPECT_THROW((void)learn_thresholds(run, 2.0, 3), std::invalid_argument);
  run.add(at(5000));
  Residual still = at(6000);
  still.at_rest = true;
  still.force = Vec3(0.1, 0.2, 0.3);
  run.add(still);
  const Thresholds t = learn_thresholds(run, 2.0, 3);
  EXPECT_EQ(t.moving.force, (2.0 * worst_force).eval());
  EXPECT_NEAR(run.moving.rms_force()[1], 1.0, 0.1) << "unit normal noise";
  EXPECT_DOUBLE_EQ(t.moving.position, 0.0) << "only 1 sample had a position";
  EXPECT_EQ(t.rest.force, t.moving.force) << "1 sample at rest is too few: the moving bounds";
  EXPECT_EQ(run.rest.samples, 1U);
  for (std::uint64_t k = 0; k < kMinimumLearningSamples; ++k) run.add(still);
  const Thresholds with_rest = learn_thresholds(run, 2.0, 3);
  EXPECT_EQ(with_rest.rest.force, Vec3(0.2, 0.4, 0.6));
  EXPECT_EQ(with_rest.rest.length, with_rest.moving.length) << "a channel no sample at rest moved takes the moving bound";
  EXPECT_EQ(learn_thresholds(run, 2.0, 3, 1e-3).rest.length, Vec3::Constant(4e-3)) << "2 counts x the margin at least";
  EXPECT_THROW((void)learn_thresholds(run, 2.0, 3, -1.0), std::invalid_argument);
  EXPECT_THROW((void)learn_thresholds(run, 0.5, 3), std::invalid_argument);
  EXPECT_THROW((void)learn_thresholds(run, 2.0, 0), std::invalid_argument);
}

TEST(Thresholds, FileRoundTripsAndEveryBadFileIsRefusedByName) {
  const tt::test::TempFile file("monitor-thresholds", ".json");
  const std::filesystem::path& path = file.path();
  Thresholds t = unit_thresholds(4);
  t.margin = 2.0;
  t.learned_moving.samples = 1234;
  t.learned_rest.samples = 99;
  save_thresholds(path, t, "test");
  const Thresholds back = load_thresholds(path);
  EXPECT_EQ(back.moving.length, t.moving.length);
  EXPECT_EQ(back.moving.force, t.moving.force);
  EXPECT_DOUBLE_EQ(back.moving.position, t.moving.position);
  EXPECT_EQ(back.rest.length, t.rest.length);
  EXPECT_EQ(back.rest.force, t.rest.force);
  EXPECT_DOUBLE_EQ(back.rest.position, t.rest.position);
  EXPECT_EQ(back.persistence, 4);
  EXPECT_EQ(back.learned_moving.samples, 1234U);
  EXPECT_EQ(back.learned_rest.samples, 99U);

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
  const std::string rest = R"("rest": {"length": [1, 1, 1], "force": [1, 1, 1], "position": 0})";
  refused("{", "parse");
  refused(R"({"moving": {"length": [1, 1], "force": [1, 1, 1], "position": 0}, )" + rest + R"(, "persistence": 3})", "moving.length");
  refused(R"({"moving": {"length": [1, 1, 0], "force": [1, 1, 1], "position": 0}, )" + rest + R"(, "persistence": 3})", "moving.length");
  refused(R"({"moving": {"length": [1, 1, 1], "force": [1, -1, 1], "position": 0}, )" + rest + R"(, "persistence": 3})", "moving.force");
  refused(R"({"moving": {"length": [1, 1, 1], "force": [1, 1, 1], "position": 0}, )" + rest + R"(, "persistence": 0})", "persistence");
  refused(R"({"moving": {"length": [1, 1, 1], "force": [1, 1, 1]}, )" + rest + R"(, "persistence": 3})", "position");
  refused(R"({"moving": {"length": [1, 1, 1], "force": [1, 1, 1], "position": 0}, "persistence": 3})", "rest");
  EXPECT_THROW((void)load_thresholds(path.string() + ".missing"), std::runtime_error);
}

// The thresholds deploy/deployments/shadow.json starts tt-monitor with: a file of this format, with means.
TEST(Thresholds, TheDeployedFileLoadsWithEveryClassAndItsMeans) {
  const Thresholds t = load_thresholds(std::string(TT_SOURCE_DIR) + "/deploy/monitor/bridge-thresholds.json");
  EXPECT_GE(t.learned_moving.samples, kMinimumLearningSamples);
  EXPECT_GE(t.learned_rest.samples, kMinimumLearningSamples);
  EXPECT_GT(t.mean_window, 0);
  EXPECT_TRUE((t.rest.length.array() < t.moving.length.array()).all()) << "at rest the bounds are the sensors'";
}

}  // namespace
}  // namespace tt::monitor
