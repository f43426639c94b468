// In-process checks of tt::dds against the `local` profile: the QoS each topic gets is the one DESIGN.md §2
// asks for, configuration errors are clear exceptions, and a writer and a reader of one process talk.

#include <gtest/gtest.h>

#include <chrono>

#include "sample_values.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

constexpr int kDomain = 47;

tt::dds::DdsOptions local_options() {
  tt::dds::DdsOptions options;
  options.profile_file = TT_LOCAL_PROFILE;
  options.profile = "tt_local";
  options.domain_id = kDomain;
  return options;
}

class LocalProfile : public ::testing::Test {
 protected:
  tt::dds::Participant participant_{local_options(), "tt-profile-test"};
};

// tt_local: UDPv4 on loopback only (deploy/profiles/local.xml says why not shared memory by default).
TEST_F(LocalProfile, ParticipantUsesOnlyLoopbackUdp) {
  const auto qos = participant_.native().get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1U);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  ASSERT_FALSE(builtin.initialPeersList.empty());
  for (const auto& locator : builtin.initialPeersList) {
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");
  }
  for (const auto& locator : builtin.metatrafficUnicastLocatorList) {
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");
  }
  EXPECT_EQ(qos.name().to_string(), "tt-profile-test");
}

TEST(LocalShmProfile, ParticipantAddsSharedMemoryToLoopbackUdp) {
  tt::dds::DdsOptions options = local_options();
  options.profile = "tt_local_shm";
  tt::dds::Participant participant{options, "tt-profile-test-shm"};
  const auto qos = participant.native().get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  EXPECT_EQ(qos.transport().user_transports.size(), 2U);
  ASSERT_FALSE(qos.wire_protocol().builtin.initialPeersList.empty());
  for (const auto& locator : qos.wire_protocol().builtin.initialPeersList)
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");
  EXPECT_TRUE(qos.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
}

TEST_F(LocalProfile, RigDescriptionIsReliableTransientLocalKeepLastOne) {
  tt::dds::Writer<tt::RigDescriptionPubSubType> writer{participant_, std::string{tt::topics::kRigDescription}};
  const auto qos = writer.native().get_qos();
  EXPECT_EQ(qos.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(qos.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(qos.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(qos.history().depth, 1);
  tt::dds::Reader<tt::RigDescriptionPubSubType> reader{participant_, std::string{tt::topics::kRigDescription}};
  EXPECT_EQ(reader.native().get_qos().durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST_F(LocalProfile, GoalStatusIsTransientLocalWithRoomForManyGoals) {
  tt::dds::Writer<tt::GoalStatusPubSubType> writer{participant_, std::string{tt::topics::kGoalStatus}};
  const auto qos = writer.native().get_qos();
  EXPECT_EQ(qos.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_GE(qos.resource_limits().max_instances, 1000);
}

TEST_F(LocalProfile, StreamsHaveDeadlinesAndCommandsALifespan) {
  tt::dds::Writer<tt::SetpointPubSubType> setpoint{participant_, std::string{tt::topics::kSetpoint}};
  tt::dds::Writer<tt::ActuatorCommandPubSubType> command{participant_, std::string{tt::topics::kActuatorCommand}};
  tt::dds::Reader<tt::RigStatePubSubType> state{participant_, std::string{tt::topics::kRigState}};
  EXPECT_EQ(setpoint.native().get_qos().deadline().period, eprosima::fastrtps::Duration_t(0, 50'000'000));
  EXPECT_EQ(command.native().get_qos().lifespan().duration, eprosima::fastrtps::Duration_t(0, 200'000'000));
  EXPECT_EQ(state.native().get_qos().deadline().period, eprosima::fastrtps::Duration_t(0, 100'000'000));
  EXPECT_EQ(state.native().get_qos().reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
}

TEST_F(LocalProfile, TruthIsBestEffortAndHealthHasAutomaticLiveliness) {
  tt::dds::Writer<tt::TwinTruthPubSubType> truth{participant_, std::string{tt::topics::kTwinTruth}};
  tt::dds::Writer<tt::HealthPubSubType> health{participant_, std::string{tt::topics::kHealth}};
  EXPECT_EQ(truth.native().get_qos().reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(health.native().get_qos().liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  EXPECT_EQ(health.native().get_qos().liveliness().lease_duration, eprosima::fastrtps::Duration_t(1, 0));
}

TEST_F(LocalProfile, PrefixedTopicTakesTheQosOfItsBaseName) {
  tt::dds::Writer<tt::RigStatePubSubType> shadow{participant_,
                                                 tt::topics::with_prefix("shadow", tt::topics::kRigState),
                                                 std::string{tt::topics::kRigState}};
  EXPECT_EQ(shadow.topic_name(), "shadow/tt/rig/state");
  EXPECT_EQ(shadow.native().get_qos().deadline().period, eprosima::fastrtps::Duration_t(0, 50'000'000));
}

TEST_F(LocalProfile, TopicWithoutProfileIsAClearError) {
  try {
    tt::dds::Writer<tt::RigStatePubSubType> writer{participant_, "tt/not/a/topic"};
    FAIL() << "no exception";
  } catch (const tt::dds::DdsError& e) {
    EXPECT_NE(std::string{e.what()}.find("tt/not/a/topic"), std::string::npos) << e.what();
  }
}

TEST_F(LocalProfile, OneTopicNameCannotCarryTwoTypes) {
  tt::dds::Writer<tt::RigStatePubSubType> state{participant_, std::string{tt::topics::kRigState}};
  EXPECT_THROW((tt::dds::Reader<tt::SetpointPubSubType>{participant_, std::string{tt::topics::kRigState},
                                                        std::string{tt::topics::kSetpoint}}),
               tt::dds::DdsError);
}

TEST_F(LocalProfile, WriterStampsSeqAndWriterIdAndAReaderGetsTheSample) {
  tt::dds::Writer<tt::RigStatePubSubType> writer{participant_, std::string{tt::topics::kRigState}};
  tt::dds::Reader<tt::RigStatePubSubType> reader{participant_, std::string{tt::topics::kRigState}};
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  std::vector<tt::RigState> received;
  tt::dds::WaitLoop loop;
  loop.on_data(reader, [&] {
    reader.take_all([&](const tt::RigState& s, const fdds::SampleInfo&) { received.push_back(s); });
  });
  auto first = tt::test::make_sample<tt::RigState>(1);
  auto second = tt::test::make_sample<tt::RigState>(2);
  ASSERT_TRUE(writer.write(first));
  ASSERT_TRUE(writer.write(second));
  ASSERT_TRUE(loop.run_until([&] { return received.size() >= 2; }, 10s));
  EXPECT_EQ(received[0].header().seq(), 1U);
  EXPECT_EQ(received[1].header().seq(), 2U);
  EXPECT_EQ(received[1].header().writer_id(), "tt-profile-test");
  EXPECT_EQ(received[1].header().stamp_ns(), second.header().stamp_ns());  // the caller's stamp is kept
  EXPECT_TRUE(tt::test::differences(second, received[1]).empty());
  EXPECT_EQ(writer.last_seq(), 2U);
}

TEST_F(LocalProfile, ReaderDestroyedBeforeItsLoopDetachesItself) {
  tt::dds::WaitLoop loop;
  int calls = 0;
  {
    tt::dds::Reader<tt::RigStatePubSubType> reader{participant_, std::string{tt::topics::kRigState}};
    loop.on_data(reader, [&] { ++calls; });
  }
  tt::dds::Writer<tt::RigStatePubSubType> writer{participant_, std::string{tt::topics::kRigState}};
  auto sample = tt::test::make_sample<tt::RigState>(1);
  writer.write(sample);
  // Nothing left to wake the loop for; it must neither crash nor call the dead reader's callback.
  EXPECT_FALSE(loop.run_until([&] { return calls > 0; }, std::chrono::milliseconds{200}));
  EXPECT_EQ(calls, 0);
}

TEST(ProfileErrors, UnknownParticipantProfileIsNamed) {
  auto options = local_options();
  options.profile = "no_such_profile";
  try {
    tt::dds::Participant participant{options, "tt-profile-test"};
    FAIL() << "no exception";
  } catch (const tt::dds::DdsError& e) {
    EXPECT_NE(std::string{e.what()}.find("no_such_profile"), std::string::npos) << e.what();
  }
}

TEST(ProfileErrors, MissingProfileFileIsNamed) {
  auto options = local_options();
  options.profile_file = "/nonexistent/profiles.xml";
  try {
    tt::dds::Participant participant{options, "tt-profile-test"};
    FAIL() << "no exception";
  } catch (const tt::dds::DdsError& e) {
    EXPECT_NE(std::string{e.what()}.find("/nonexistent/profiles.xml"), std::string::npos) << e.what();
  }
}

}  // namespace
