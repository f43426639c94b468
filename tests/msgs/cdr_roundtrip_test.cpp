// Every message type survives CDR serialisation through its generated TopicDataType unchanged, field by field;
// and a payload that is cut short is refused, not read past its end.

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <set>
#include <string_view>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "sample_values.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class PubSubType> class CdrRoundTrip : public ::testing::Test {
 protected:
  using Data = typename PubSubType::type;

  // Serialises with a payload sized as the type says it needs.
  static std::unique_ptr<SerializedPayload_t> serialize(PubSubType& type, Data& sample) {
    const std::uint32_t size = type.getSerializedSizeProvider(&sample)();
    auto payload = std::make_unique<SerializedPayload_t>(size);
    EXPECT_TRUE(type.serialize(&sample, payload.get()));
    EXPECT_LE(payload->length, size);
    return payload;
  }
};

using AllTypes = ::testing::Types<tt::RigDescriptionPubSubType, tt::GoalPubSubType, tt::GoalStatusPubSubType,
                                  tt::SetpointPubSubType, tt::ActuatorCommandPubSubType, tt::IkStatusPubSubType,
                                  tt::RigStatePubSubType, tt::RigControlPubSubType, tt::TwinTruthPubSubType,
                                  tt::HealthPubSubType, tt::AlarmPubSubType>;

class TypeName {
 public:
  template <class T> static std::string GetName(int) { return T{}.getName(); }
};
TYPED_TEST_SUITE(CdrRoundTrip, AllTypes, TypeName);

TYPED_TEST(CdrRoundTrip, EveryFieldSurvivesSerialisation) {
  TypeParam type;
  auto sample = tt::test::make_sample<typename TestFixture::Data>(7);
  // Guard against a vacuous comparison: the filled sample must differ from a default one in every leaf.
  const typename TestFixture::Data blank{};
  ASSERT_EQ(tt::test::differences(sample, blank).size(), tt::test::leaf_count(sample));

  auto payload = TestFixture::serialize(type, sample);
  typename TestFixture::Data decoded{};
  ASSERT_TRUE(type.deserialize(payload.get(), &decoded));
  const auto diff = tt::test::differences(sample, decoded);
  EXPECT_TRUE(diff.empty()) << ::testing::PrintToString(diff);
}

TYPED_TEST(CdrRoundTrip, DifferentSamplesGiveDifferentPayloads) {
  TypeParam type;
  auto a = tt::test::make_sample<typename TestFixture::Data>(1);
  auto b = tt::test::make_sample<typename TestFixture::Data>(2);
  auto pa = TestFixture::serialize(type, a);
  auto pb = TestFixture::serialize(type, b);
  ASSERT_EQ(pa->length, pb->length);  // same shape, same size: the salts only change values
  EXPECT_NE(std::memcmp(pa->data, pb->data, pa->length), 0);
}

TYPED_TEST(CdrRoundTrip, PayloadStartsWithLittleEndianCdrEncapsulation) {
  // MCAP recordings and other vendors rely on the plain CDR encapsulation header (DESIGN.md §6, §9).
  TypeParam type;
  auto sample = tt::test::make_sample<typename TestFixture::Data>(3);
  auto payload = TestFixture::serialize(type, sample);
  ASSERT_GE(payload->length, 4U);
  EXPECT_EQ(payload->data[0], 0x00);
  EXPECT_EQ(payload->data[1], 0x01);  // CDR_LE
}

TYPED_TEST(CdrRoundTrip, TruncatedPayloadIsRefused) {
  TypeParam type;
  auto sample = tt::test::make_sample<typename TestFixture::Data>(4);
  auto payload = TestFixture::serialize(type, sample);
  // Cut in the middle of the body; the last few bytes can be alignment padding, so keep well clear of them.
  const std::uint32_t full = payload->length;
  for (std::uint32_t cut : {full / 2U, 6U}) {
    payload->length = cut;
    typename TestFixture::Data decoded{};
    EXPECT_FALSE(type.deserialize(payload.get(), &decoded)) << "accepted a payload of " << cut << " of " << full;
  }
}

TEST(GoalStatusKey, InstanceIsTheGoalId) {
  tt::GoalStatusPubSubType type;
  ASSERT_TRUE(type.m_isGetKeyDefined);
  auto a = tt::test::make_sample<tt::GoalStatus>(1);
  auto b = tt::test::make_sample<tt::GoalStatus>(2);  // other state, progress, ...
  b.goal_id(a.goal_id());
  auto c = a;
  c.goal_id("another goal");
  eprosima::fastrtps::rtps::InstanceHandle_t ka, kb, kc;
  ASSERT_TRUE(type.getKey(&a, &ka));
  ASSERT_TRUE(type.getKey(&b, &kb));
  ASSERT_TRUE(type.getKey(&c, &kc));
  EXPECT_EQ(ka, kb);
  EXPECT_NE(ka, kc);
}

TEST(Topics, NamesAreDistinctAndUnderTt) {
  std::set<std::string_view> names(std::begin(tt::topics::kAll), std::end(tt::topics::kAll));
  EXPECT_EQ(names.size(), std::size(tt::topics::kAll));
  for (auto name : names) EXPECT_TRUE(name.starts_with("tt/")) << name;
  EXPECT_EQ(tt::topics::kAll[0], tt::topics::kRigDescription);
}

TEST(Topics, PrefixIsJoinedWithOneSlash) {
  EXPECT_EQ(tt::topics::with_prefix("", tt::topics::kRigState), "tt/rig/state");
  EXPECT_EQ(tt::topics::with_prefix("shadow", tt::topics::kRigState), "shadow/tt/rig/state");
  EXPECT_EQ(tt::topics::with_prefix("shadow/", tt::topics::kRigState), "shadow/tt/rig/state");
}

}  // namespace
