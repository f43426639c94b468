// The register map against hand-computed register images (the documented wire format) and its range checks.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tt/modbus_map/register_map.hpp"

namespace mm = tt::modbus_map;

namespace {

mm::HostCommand valid_command() {
  mm::HostCommand c;
  c.host_heartbeat = 7;
  for (auto& a : c.axis) {
    a.length_target = 0.844515;
    a.rate_target = -0.25;
    a.force_feedforward = 84.45;
    a.control = mm::kControlEnable;
  }
  return c;
}

mm::ControllerStatus valid_status() {
  mm::ControllerStatus s;
  s.heartbeat = 65535;
  for (auto& a : s.axis) {
    a.length = 0.75;
    a.velocity = 0.001;
    a.pressure_a = 2.3e6;
    a.pressure_b = 2.5e6;
    a.valve_command = -0.5;
  }
  return s;
}

}  // namespace

TEST(RegisterMap, Int32IsHighWordFirstTwosComplement) {
  std::array<std::uint16_t, 2> regs{};
  mm::put_i32(regs, 0, -2);
  EXPECT_EQ(regs[0], 0xFFFF);
  EXPECT_EQ(regs[1], 0xFFFE);
  mm::put_i32(regs, 0, 844515);  // 0x000CE2E3
  EXPECT_EQ(regs[0], 0x000C);
  EXPECT_EQ(regs[1], 0xE2E3);
  EXPECT_EQ(mm::get_i32(regs, 0), 844515);
}

TEST(RegisterMap, CommandImageMatchesTheDocumentedLayout) {
  const mm::Result<mm::HoldingImage> image = mm::encode_command(valid_command(), mm::AxisRange{});
  ASSERT_TRUE(image.ok()) << image.error;
  const mm::HoldingImage& r = *image.value;
  EXPECT_EQ(r[0], 7);
  // Axis 1 block at 24: 844515 um = 0x000CE2E3; -250000 um/s = 0xFFFC2F70; 8445 cN = 0x000020FD.
  EXPECT_EQ(r[24], 0x000C);
  EXPECT_EQ(r[25], 0xE2E3);
  EXPECT_EQ(r[26], 0xFFFC);
  EXPECT_EQ(r[27], 0x2F70);
  EXPECT_EQ(r[28], 0x0000);
  EXPECT_EQ(r[29], 0x20FD);
  EXPECT_EQ(r[30], mm::kControlEnable);
}

TEST(RegisterMap, CommandRoundTripsToTheCount) {
  const mm::Result<mm::HoldingImage> image = mm::encode_command(valid_command(), mm::AxisRange{});
  ASSERT_TRUE(image.ok());
  const mm::Result<mm::HostCommand> back = mm::decode_command(*image.value, mm::AxisRange{});
  ASSERT_TRUE(back.ok()) << back.error;
  for (const auto& a : back.value->axis) {
    EXPECT_NEAR(a.length_target, 0.844515, 0.5e-6);
    EXPECT_NEAR(a.rate_target, -0.25, 0.5e-6);
    EXPECT_NEAR(a.force_feedforward, 84.45, 0.005);
    EXPECT_EQ(a.control, mm::kControlEnable);
  }
}

TEST(RegisterMap, StatusRoundTripsToTheCount) {
  const mm::Result<mm::InputImage> image = mm::encode_status(valid_status());
  ASSERT_TRUE(image.ok()) << image.error;
  EXPECT_EQ((*image.value)[0], mm::kMapVersion);
  // Axis 2 valve at 16 + 32 + 8: -5000 as int16.
  EXPECT_EQ((*image.value)[56], static_cast<std::uint16_t>(-5000));
  const mm::Result<mm::ControllerStatus> back = mm::decode_status(*image.value, mm::AxisRange{});
  ASSERT_TRUE(back.ok()) << back.error;
  EXPECT_EQ(back.value->heartbeat, 65535);
  for (const auto& a : back.value->axis) {
    EXPECT_NEAR(a.length, 0.75, 0.5e-6);
    EXPECT_NEAR(a.velocity, 0.001, 0.5e-6);
    EXPECT_NEAR(a.pressure_a, 2.3e6, 0.5);
    EXPECT_NEAR(a.valve_command, -0.5, 1e-12);
  }
}

TEST(RegisterMap, OutOfRangeOrNonFiniteCommandsAreRejectedNotClamped) {
  const mm::AxisRange range{};
  for (const double bad : {0.4999, 1.2001, std::nan(""), std::numeric_limits<double>::infinity()}) {
    mm::HostCommand c = valid_command();
    c.axis[1].length_target = bad;
    EXPECT_FALSE(mm::encode_command(c, range).ok()) << bad;
  }
  mm::HostCommand fast = valid_command();
  fast.axis[0].rate_target = 2.5;
  EXPECT_FALSE(mm::encode_command(fast, range).ok());
  mm::HostCommand bits = valid_command();
  bits.axis[2].control = 0x0100;
  EXPECT_FALSE(mm::encode_command(bits, range).ok());
}

TEST(RegisterMap, ControllerRejectsARawImageOutsideTheStrokeWhenEnabled) {
  mm::HoldingImage image = *mm::encode_command(valid_command(), mm::AxisRange{}).value;
  mm::put_i32(image, mm::kCommandBase + mm::kCmdTargetLength, 5'000'000);  // 5 m
  const mm::Result<mm::HostCommand> c = mm::decode_command(image, mm::AxisRange{});
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.error.find("axis 0 target length"), std::string::npos) << c.error;
  // The same value with the axis disabled is ignored (a disabled axis holds), but unknown bits never are.
  image[mm::kCommandBase + mm::kCmdControlWord] = 0;
  EXPECT_TRUE(mm::decode_command(image, mm::AxisRange{}).ok());
  image[mm::kCommandBase + mm::kCmdControlWord] = 0x8000;
  EXPECT_FALSE(mm::decode_command(image, mm::AxisRange{}).ok());
}

TEST(RegisterMap, MalformedStatusIsRejected) {
  const mm::InputImage good = *mm::encode_status(valid_status()).value;
  const mm::AxisRange range{};
  auto rejected = [&](auto mutate) {
    mm::InputImage r = good;
    mutate(r);
    return !mm::decode_status(r, range).ok();
  };
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kMapVersionRegister] = 2; }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { mm::put_i32(r, mm::kStatusBase + mm::kStLength, -1); }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { mm::put_i32(r, mm::kStatusBase + 16 + mm::kStLength, 1'300'000); }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { mm::put_i32(r, mm::kStatusBase + mm::kStVelocity, 20'000'000); }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { mm::put_i32(r, mm::kStatusBase + mm::kStPressureA, 200'000'000); }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kStatusBase + mm::kStValveCommand] = 10001; }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kStatusBase + mm::kStStatusWord] = 0x0010; }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kStatusBase + mm::kStFaultCode] = 99; }));
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kStatusBase + mm::kStFaultCode] = 2; }));  // no fault bit
  EXPECT_TRUE(rejected([](mm::InputImage& r) { r[mm::kStatusBase + 12] = 1; }));
  EXPECT_FALSE(rejected([](mm::InputImage&) {}));
  EXPECT_FALSE(mm::decode_status(std::span<const std::uint16_t>(good.data(), 10), range).ok());
}
