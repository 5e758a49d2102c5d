// Edge validation (common/validate.hpp): each validator accepts what the
// run's own processes send and rejects each kind of bad sample with its
// reason; RejectLog counts per kind and logs once per source.
//
// Each validator's cases are one table: a good sample, and per row one
// change to it (on a fresh copy) and the verdict it must get.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "roundup/common/validate.hpp"
#include "roundup_test/expect.hpp"
#include "roundup_test/samples.hpp"

namespace roundup {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

Edge edge(int64_t tick = 100) { return test::default_edge(tick); }

/// One row of a validator's table: `change` applied to a copy of the good
/// sample must make the validator say `expected`.
template <class Sample>
struct Change {
  const char* name;
  std::function<void(Sample&)> change;
  Reject expected;
};

/// Every row of `rows` on a copy of `good`, judged by `judge(sample)`.
template <class Sample, class Judge>
void expect_verdicts(const Sample& good, const std::vector<Change<Sample>>& rows, Judge judge) {
  test::each_case(rows, [&](const Change<Sample>& row) {
    Sample s = good;
    row.change(s);
    EXPECT_EQ(judge(s), row.expected);
  });
}

TEST(Validate, EdgeFromParams) {
  const Edge e = edge();
  EXPECT_EQ(e.mission_count, 9);
  EXPECT_EQ(e.target_count, 3);
  EXPECT_EQ(e.obstacle_count, 15);
  Role r;
  EXPECT_TRUE(e.role_of(101, r));
  EXPECT_EQ(r, Role::Target);
  EXPECT_FALSE(e.role_of(77, r));
}

TEST(Validate, Command) {
  struct Row {
    const char* name;
    Command command;
    int64_t edge_tick;
    Reject expected;
  };
  const Row rows[] = {
      {"a mission UAV", {1, 100, 5, 0.1}, 100, Reject::Ok},
      {"targets command too", {101, 100, 5, 0.1}, 100, Reject::Ok},
      {"the hello", {1, kHelloTick, 0, 0}, 100, Reject::Ok},
      {"a stalled process is back", {1, kStillHereTick, 0, 0}, 100, Reject::Ok},
      {"a negative tick", {1, -3, 0, 0}, 100, Reject::OutOfRange},
      {"v nan", {1, 100, kNan, 0}, 100, Reject::NotFinite},
      {"omega inf", {1, 100, 0, kInf}, 100, Reject::NotFinite},
      {"unknown id", {77, 100, 1, 0}, 100, Reject::UnknownId},
      {"stale", {1, 50, 1, 0}, 100, Reject::StaleTick},
      {"20 behind: still accepted", {1, 80, 1, 0}, 100, Reject::Ok},
      {"21 ahead", {1, 121, 1, 0}, 100, Reject::FutureTick},
      {"20 ahead", {1, 120, 1, 0}, 100, Reject::Ok},
      {"tick -5", {1, -5, 1, 0}, 100, Reject::OutOfRange},
      {"before the run starts, no tick checks", {1, 100000, 1, 0}, -1, Reject::Ok},
  };
  test::each_case(rows, [](const Row& r) { EXPECT_EQ(validate(r.command, edge(r.edge_tick)), r.expected); });
}

TEST(Validate, Claim) {
  const Edge e = edge();
  Claim c;
  c.uav_id = 2;
  c.tick = 100;
  c.target_id = 101;
  c.cluster = 101;
  c.slot = 1;
  c.slot_position = Vec2(50, 60);
  c.cost = 12.5;
  expect_verdicts<Claim>(c,
                         {
                             {"the good claim", [](Claim&) {}, Reject::Ok},
                             {"a target as claimer", [](Claim& b) { b.uav_id = 101; }, Reject::WrongRole},
                             {"unknown target", [](Claim& b) { b.target_id = 999; }, Reject::UnknownId},
                             {"a mission UAV as a target", [](Claim& b) { b.target_id = 3; }, Reject::WrongRole},
                             {"cost nan", [](Claim& b) { b.cost = kNan; }, Reject::NotFinite},
                             {"slot far away", [](Claim& b) { b.slot_position = Vec2(1e6, 0); }, Reject::OutOfArena},
                             {"slot -7", [](Claim& b) { b.slot = -7; }, Reject::OutOfRange},
                             {"escape mode 9", [](Claim& b) { b.escape_mode = 9; }, Reject::OutOfRange},
                             {"no target", [](Claim& b) { b.target_id = b.cluster = b.slot = -1; }, Reject::Ok},
                         },
                         [&](const Claim& b) { return validate(b, e); });
}

TEST(Validate, ClaimCandidates) {
  const Edge e = edge();
  Claim c;
  c.uav_id = 2;
  c.tick = 100;
  c.candidates.push_back(Claim::SlotCost{101, 0, 3.5});
  expect_verdicts<Claim>(c,
                         {
                             {"the good candidates", [](Claim&) {}, Reject::Ok},
                             {"cost nan", [](Claim& b) { b.candidates[0].cost = kNan; }, Reject::NotFinite},
                             {"a mission UAV as a cluster",
                              [](Claim& b) {
                                b.candidates[0] = Claim::SlotCost{4, 0, 1.0};
                              },
                              Reject::WrongRole},
                             {"257 candidates",
                              [](Claim& b) {
                                b.candidates.assign(257, Claim::SlotCost{101, 0, 1.0});
                              },
                              Reject::Oversized},
                         },
                         [&](const Claim& b) { return validate(b, e); });
}

TEST(Validate, Bid) {
  const Edge e = edge();
  Bid b;
  b.uav_id = 5;
  b.tick = 100;
  b.cluster_key = 102;
  b.slot = 1;
  b.price = 2.5;
  b.prices.push_back(SlotPrice{102, 1, 2.5});
  expect_verdicts<Bid>(b,
                       {
                           {"the good bid", [](Bid&) {}, Reject::Ok},
                           {"price inf", [](Bid& x) { x.price = kInf; }, Reject::NotFinite},
                           {"a target bids", [](Bid& x) { x.uav_id = 101; }, Reject::WrongRole},
                           {"unknown cluster", [](Bid& x) { x.prices[0].cluster_key = 999; }, Reject::UnknownId},
                           {"a price nan", [](Bid& x) { x.prices[0].price = kNan; }, Reject::NotFinite},
                           {"slot -3", [](Bid& x) { x.slot = -3; }, Reject::OutOfRange},
                           {"tick 500", [](Bid& x) { x.tick = 500; }, Reject::FutureTick},
                       },
                       [&](const Bid& x) { return validate(x, e); });
}

TEST(Validate, Perception) {
  const Edge e = edge();
  Perception pe;
  pe.uav_id = 4;
  pe.tick = 100;
  pe.position = Vec2(199.5, -0.5);  // noise at a wall is fine
  pe.targets.push_back(TargetObservation{102, 100, Vec2(10, 10), Vec2(1, 1)});
  const TargetObservation seen = pe.targets[0];
  const auto judge = [&](const Perception& b) { return validate(b, e); };
  expect_verdicts<Perception>(
      pe,
      {
          {"the good perception", [](Perception&) {}, Reject::Ok},
          {"position inf", [](Perception& b) { b.position = Vec2(kInf, 0); }, Reject::NotFinite},
          {"position out of the arena", [](Perception& b) { b.position = Vec2(-300, 0); }, Reject::OutOfArena},
          {"more targets than the run has", [&](Perception& b) { b.targets.assign(4, seen); }, Reject::Oversized},
          {"a mission UAV as a target", [](Perception& b) { b.targets[0].target_id = 5; }, Reject::WrongRole},
          {"sensed in the future", [](Perception& b) { b.targets[0].stamp_tick = 101; }, Reject::FutureTick},
          {"velocity nan", [](Perception& b) { b.targets[0].velocity = Vec2(kNan, 0); }, Reject::NotFinite},
          {"unknown sender", [](Perception& b) { b.uav_id = 77; }, Reject::UnknownId},
      },
      judge);
  // Its claim in short (ClaimSummary) gets the claim's checks.
  Perception with_claim = pe;
  with_claim.claim.target_id = 101;
  with_claim.claim.cluster = 101;
  with_claim.claim.slot = 2;
  with_claim.claim.cost = 14.5;
  expect_verdicts<Perception>(
      with_claim,
      {
          {"the good claim", [](Perception&) {}, Reject::Ok},
          {"claim cost inf", [](Perception& c) { c.claim.cost = kInf; }, Reject::NotFinite},
          {"claim of an unknown target", [](Perception& c) { c.claim.target_id = 999; }, Reject::UnknownId},
          {"a mission UAV as a cluster key", [](Perception& c) { c.claim.cluster = 3; }, Reject::WrongRole},
          {"claim slot 256", [](Perception& c) { c.claim.slot = 256; }, Reject::OutOfRange},
      },
      judge);
}

// What a perception relays (uav.comm_range): roster ids of the right role,
// nothing newer than the perception, finite, one entry per UAV and target.
TEST(Validate, PerceptionRelayed) {
  const Edge e = edge();
  Perception pe;
  pe.uav_id = 4;
  pe.tick = 100;
  pe.position = Vec2(50, 50);
  pe.relayed_uavs.push_back(RelayedUav{2, 90, 1, Vec2(20, 20), 0.5, {}});
  pe.relayed_tracks.push_back(RelayedTrack{2, TargetObservation{102, 40, Vec2(10, 10), Vec2(1, 1)}});
  pe.relayed_bids.push_back(RelayedBid{3, 95, 1, 77, 101, 2, 4.5});
  const RelayedUav u = pe.relayed_uavs[0];
  const RelayedTrack t = pe.relayed_tracks[0];
  const RelayedBid bid = pe.relayed_bids[0];
  const auto judge = [&](const Perception& b) { return validate(b, e); };
  expect_verdicts<Perception>(
      pe,
      {
          {"the good relay lists (an old track is fine)", [](Perception&) {}, Reject::Ok},
          {"a target as a relayed pursuer", [](Perception& b) { b.relayed_uavs[0].uav_id = 101; }, Reject::WrongRole},
          {"a relayed pursuer from the future", [](Perception& b) { b.relayed_uavs[0].tick = 101; },
           Reject::FutureTick},
          {"heading nan", [](Perception& b) { b.relayed_uavs[0].heading = kNan; }, Reject::NotFinite},
          {"negative hops", [](Perception& b) { b.relayed_uavs[0].hops = -1; }, Reject::OutOfRange},
          {"more pursuers than the run has", [&](Perception& b) { b.relayed_uavs.assign(10, u); }, Reject::Oversized},
          {"more tracks than the run has", [&](Perception& b) { b.relayed_tracks.assign(4, t); }, Reject::Oversized},
          {"unknown source", [](Perception& b) { b.relayed_tracks[0].source = 77; }, Reject::UnknownId},
          {"a track from the future", [](Perception& b) { b.relayed_tracks[0].observation.stamp_tick = 101; },
           Reject::FutureTick},
          {"track position inf", [](Perception& b) { b.relayed_tracks[0].observation.position = Vec2(kInf, 0); },
           Reject::NotFinite},
          {"a bid's price nan", [](Perception& b) { b.relayed_bids[0].price = kNan; }, Reject::NotFinite},
          {"a bid from the future", [](Perception& b) { b.relayed_bids[0].tick = 101; }, Reject::FutureTick},
          {"a bid on a pursuer's id as cluster", [](Perception& b) { b.relayed_bids[0].cluster_key = 2; },
           Reject::WrongRole},
          {"a bid's slot out of range", [](Perception& b) { b.relayed_bids[0].slot = 300; }, Reject::OutOfRange},
          {"a bid by an unknown pursuer", [](Perception& b) { b.relayed_bids[0].uav_id = 77; }, Reject::UnknownId},
          {"more bids than the run has", [&](Perception& b) { b.relayed_bids.assign(10, bid); }, Reject::Oversized},
      },
      judge);
}

TEST(Validate, SensorFrame) {
  const Edge e = edge();
  SensorFrame f;
  f.uav_id = 3;
  f.tick = 101;
  f.position = Vec2(100, 100);
  f.targets.push_back(Detection{101, Vec2(120, 100), Vec2(0, 0)});
  f.uavs.push_back(Detection{4, Vec2(90, 100), Vec2(0, 0)});
  f.obstacles.push_back(ObstacleDetection{6, Vec2(100, 130), Vec2(1, 0), 5.0, true});
  EXPECT_EQ(validate(f, 4, e), Reject::UnknownId);  // not this receiver's frame
  const ObstacleDetection seen = f.obstacles[0];
  expect_verdicts<SensorFrame>(
      f,
      {
          {"the good frame", [](SensorFrame&) {}, Reject::Ok},
          {"heading nan", [](SensorFrame& b) { b.heading = kNan; }, Reject::NotFinite},
          {"itself among the UAVs",
           [](SensorFrame& b) {
             b.uavs.push_back(Detection{3, Vec2(1, 1), Vec2(0, 0)});
           },
           Reject::OutOfRange},
          {"a target among the UAVs", [](SensorFrame& b) { b.uavs[0].uav_id = 101; }, Reject::WrongRole},
          {"obstacle radius -1", [](SensorFrame& b) { b.obstacles[0].radius = -1; }, Reject::OutOfRange},
          {"unknown obstacle", [](SensorFrame& b) { b.obstacles[0].obstacle_id = 16; }, Reject::UnknownId},
          {"16 obstacles", [&](SensorFrame& b) { b.obstacles.assign(16, seen); }, Reject::Oversized},
          {"tick 10", [](SensorFrame& b) { b.tick = 10; }, Reject::StaleTick},
      },
      [&](const SensorFrame& b) { return validate(b, 3, e); });
}

TEST(Validate, Clock) {
  struct Row {
    const char* name;
    int64_t tick;
    std::vector<int> live;
    Reject expected;
  };
  const Row rows[] = {
      {"the good clock", 101, {1, 2, 3, 101}, Reject::Ok},
      {"tick -1", -1, {1}, Reject::OutOfRange},
      {"stale", 10, {1}, Reject::StaleTick},
      {"unknown id", 101, {1, 77}, Reject::UnknownId},
      {"not ascending", 101, {2, 1}, Reject::OutOfRange},
      {"more ids than bodies", 101, std::vector<int>(13, 1), Reject::Oversized},
  };
  const Edge e = edge();
  test::each_case(rows, [&](const Row& r) { EXPECT_EQ(validate_clock(r.tick, r.live, e), r.expected); });
}

TEST(Validate, RejectLogCountsAndLogsOncePerSource) {
  RejectLog log;
  EXPECT_TRUE(log.add("command", Reject::NotFinite, "forge"));
  EXPECT_FALSE(log.add("command", Reject::NotFinite, "forge"));
  EXPECT_FALSE(log.add("command", Reject::UnknownId, "forge"));  // same source, other kind: counted only
  EXPECT_TRUE(log.add("claim", Reject::NotFinite, "forge"));
  EXPECT_TRUE(log.add("command", Reject::NotFinite, "other"));
  EXPECT_EQ(log.total(), 5u);
  EXPECT_EQ(log.json(), R"({"claim":{"not_finite":1},"command":{"not_finite":3,"unknown_id":1}})");
  EXPECT_EQ(log.text(), "claim: not_finite 1; command: not_finite 3 unknown_id 1");
  EXPECT_EQ(RejectLog().json(), "{}");
}

}  // namespace
}  // namespace roundup
