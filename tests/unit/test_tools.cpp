// The pure parts of the observation tools (deploy/tools): base64 of the CDR
// bytes in recordings, the JSON form of samples, topic names, and a CDR
// round trip through the type support that roundup-replay relies on.
#include <gtest/gtest.h>

#include <stdexcept>

#include "base64.hpp"
#include "roundup.h"
#include "roundup/dds/convert.hpp"
#include "roundupTypeObject.h"
#include "tap.hpp"
#include "tools.hpp"
#include "topic_json.hpp"

namespace roundup::tools {
namespace {

TEST(Base64, KnownVectorsOfRfc4648) {
  const auto b = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  EXPECT_EQ(base64_encode(b("")), "");
  EXPECT_EQ(base64_encode(b("f")), "Zg==");
  EXPECT_EQ(base64_encode(b("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(b("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(b("foobar")), "Zm9vYmFy");
  EXPECT_EQ(base64_decode("Zm9vYg=="), b("foob"));
  EXPECT_THROW(base64_decode("Zm9v!"), std::invalid_argument);
}

TEST(Base64, RoundTripOfEveryByte) {
  std::vector<uint8_t> all;
  for (int i = 0; i < 256; ++i) all.push_back(static_cast<uint8_t>(i));
  for (std::size_t n = 0; n < 8; ++n) {
    const std::vector<uint8_t> part(all.begin(), all.end() - static_cast<long>(n));
    EXPECT_EQ(base64_decode(base64_encode(part)), part) << n;
  }
}

TEST(Topics, ShortAndFullNamesResolveUnknownIsNamed) {
  EXPECT_EQ(resolve_topics({"state", "roundup/clock"}), (std::vector<std::string>{"roundup/state", "roundup/clock"}));
  try {
    resolve_topics({"stat"});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'stat'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("roundup/perception"), std::string::npos);
  }
  const dds::TopicInfo state = dds::topic_info(dds::TopicKind::State);
  EXPECT_EQ(state.type_name, "roundup::msg::State");
  EXPECT_TRUE(state.keyed);
  EXPECT_FALSE(state.reliable);
  EXPECT_TRUE(dds::topic_info(dds::TopicKind::Event).keep_all);
  EXPECT_TRUE(dds::topic_info(dds::TopicKind::Scenario).transient_local);
  // Deadline QoS only where it is read: the world's count of missed commands.
  EXPECT_EQ(dds::topic_info(dds::TopicKind::Command).deadline_s, 2.0);
  EXPECT_EQ(dds::topic_info(dds::TopicKind::Sensor).deadline_s, 0.0);
  EXPECT_EQ(dds::topic_info(dds::TopicKind::Perception).deadline_s, 0.0);
}

TEST(SampleJson, StateHasTheIdlFieldNames) {
  msg::State s;
  s.uav_id(7);
  s.tick(42);
  s.role(1);
  s.position().x(1.5);
  s.position().y(-2.25);
  s.heading(0.5);
  s.speed(3.0);
  s.alive(true);
  s.assigned_target(-1);
  const auto j = sample_to_json(dds::TopicKind::State, &s);
  EXPECT_EQ(j.dump(), R"({"alive":true,"assigned_target":-1,"heading":0.5,"position":{"x":1.5,"y":-2.25},"role":1,)"
                      R"("speed":3.0,"tick":42,"uav_id":7})");
  EXPECT_EQ(sample_uav_id(dds::TopicKind::State, &s), 7);
}

TEST(SampleJson, EventDetailIsEmbeddedWhenItIsJson) {
  msg::Event e;
  e.kind("capture");
  e.detail(R"({"target":101})");
  EXPECT_EQ(sample_to_json(dds::TopicKind::Event, &e)["detail"]["target"], 101);
  e.detail("not json");
  EXPECT_EQ(sample_to_json(dds::TopicKind::Event, &e)["detail"], "not json");
}

TEST(Cdr, ASerializedSampleDeserializesToTheSameSample) {
  registerroundupTypes();
  fdds::TypeSupport ts = dds::make_type_support(dds::TopicKind::Claim);
  msg::Claim c;
  c.uav_id(3);
  c.tick(99);
  c.allocation_digest(0xfeedfacecafebeefULL);
  c.slot_position().x(12.5);
  const std::vector<uint8_t> bytes = serialize(ts, &c);
  ASSERT_GT(bytes.size(), 4u);
  msg::Claim back;
  ASSERT_TRUE(deserialize(ts, bytes, &back));
  EXPECT_EQ(sample_to_json(dds::TopicKind::Claim, &back), sample_to_json(dds::TopicKind::Claim, &c));
}

// The relay lists survive the wire (to_msg, CDR, from_msg) and the tools
// print them.
TEST(Cdr, APerceptionCarriesItsRelayLists) {
  registerroundupTypes();
  Perception p;
  p.uav_id = 4;
  p.tick = 120;
  p.relayed_uavs.push_back(RelayedUav{2, 118, 1, Vec2(20, 30), 0.5, ClaimSummary{3, 1, 2, 101, 101, 1, 9.5}});
  p.relayed_tracks.push_back(RelayedTrack{2, TargetObservation{101, 117, Vec2(70, 80), Vec2(1, 0)}});
  p.relayed_bids.push_back(RelayedBid{3, 117, 2, 0xabcdefULL, 101, 2, 4.25});
  const msg::Perception m = dds::to_msg(p);
  fdds::TypeSupport ts = dds::make_type_support(dds::TopicKind::Perception);
  const std::vector<uint8_t> bytes = serialize(ts, &m);
  msg::Perception back_msg;
  ASSERT_TRUE(deserialize(ts, bytes, &back_msg));
  const Perception back = dds::from_msg(back_msg);
  ASSERT_EQ(back.relayed_uavs.size(), 1u);
  EXPECT_EQ(back.relayed_uavs[0].hops, 1);
  EXPECT_EQ(back.relayed_uavs[0].claim.slot, 1);
  ASSERT_EQ(back.relayed_tracks.size(), 1u);
  EXPECT_EQ(back.relayed_tracks[0].observation.stamp_tick, 117);
  ASSERT_EQ(back.relayed_bids.size(), 1u);
  EXPECT_EQ(back.relayed_bids[0].layout, 0xabcdefULL);
  EXPECT_EQ(back.relayed_bids[0].price, 4.25);
  const auto j = sample_to_json(dds::TopicKind::Perception, &back_msg);
  EXPECT_EQ(j["relayed_uavs"][0]["hops"], 1);
  EXPECT_EQ(j["relayed_tracks"][0]["source"], 2);
  EXPECT_EQ(j["relayed_bids"][0]["slot"], 2);
  EXPECT_EQ(j["relayed_bids"][0]["price"], 4.25);
}

// The claim in short that rides on a perception (how agents hear each
// other's claims) survives the wire: to_msg, CDR, from_msg, and the JSON
// the tools print names its fields.
TEST(Cdr, APerceptionCarriesItsClaimInShort) {
  registerroundupTypes();
  Perception p;
  p.uav_id = 4;
  p.tick = 120;
  p.position = Vec2(50, 60);
  p.targets.push_back(TargetObservation{102, 119, Vec2(70, 80), Vec2(1, -1)});
  p.claim = ClaimSummary{7, 0x1234567890abcdefULL, 0xfedcba0987654321ULL, 102, 101, 2, 17.25};
  const msg::Perception m = dds::to_msg(p);
  fdds::TypeSupport ts = dds::make_type_support(dds::TopicKind::Perception);
  const std::vector<uint8_t> bytes = serialize(ts, &m);
  msg::Perception back_msg;
  ASSERT_TRUE(deserialize(ts, bytes, &back_msg));
  const Perception back = dds::from_msg(back_msg);
  EXPECT_EQ(back.claim.version, 7u);
  EXPECT_EQ(back.claim.input_digest, 0x1234567890abcdefULL);
  EXPECT_EQ(back.claim.allocation_digest, 0xfedcba0987654321ULL);
  EXPECT_EQ(back.claim.target_id, 102);
  EXPECT_EQ(back.claim.cluster, 101);
  EXPECT_EQ(back.claim.slot, 2);
  EXPECT_EQ(back.claim.cost, 17.25);
  ASSERT_EQ(back.targets.size(), 1u);
  EXPECT_EQ(back.targets[0].target_id, 102);
  const auto j = sample_to_json(dds::TopicKind::Perception, &back_msg);
  EXPECT_EQ(j["claim"]["target_id"], 102);
  EXPECT_EQ(j["claim"]["slot"], 2);
  EXPECT_EQ(j["claim"]["cost"], 17.25);

  // A sample without the field (every member zero, as an older writer's
  // arrives) reads as no claim, which the edge accepts.
  msg::Perception old_msg = dds::to_msg(p);
  old_msg.claim(msg::ClaimSummary{});
  const Perception old = dds::from_msg(old_msg);
  EXPECT_EQ(old.claim.target_id, -1);
  EXPECT_EQ(old.claim.cluster, -1);
  EXPECT_EQ(old.claim.slot, -1);
}

}  // namespace
}  // namespace roundup::tools
