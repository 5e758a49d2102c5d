// Edge validation (common/validate.hpp): each validator accepts what the
// run's own processes send and rejects each kind of bad sample with its
// reason; RejectLog counts per kind and logs once per source.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roundup/common/validate.hpp"

namespace roundup {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

Edge edge(int64_t tick = 100) {
  Params p;  // 9 vs 3, 5 static + 10 dynamic obstacles, arena 200 x 200
  std::vector<RosterEntry> roster;
  for (int i = 0; i < p.uav.count; ++i) roster.push_back({mission_id(i), Role::Mission});
  for (int j = 0; j < p.target.count; ++j) roster.push_back({target_id(j), Role::Target});
  Edge e = Edge::from(p, roster);
  e.tick = tick;
  return e;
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
  const Edge e = edge();
  EXPECT_EQ(validate(Command{1, 100, 5, 0.1}, e), Reject::Ok);
  EXPECT_EQ(validate(Command{101, 100, 5, 0.1}, e), Reject::Ok);  // targets command too
  EXPECT_EQ(validate(Command{1, kHelloTick, 0, 0}, e), Reject::Ok);      // the hello
  EXPECT_EQ(validate(Command{1, kStillHereTick, 0, 0}, e), Reject::Ok);  // a stalled process is back
  EXPECT_EQ(validate(Command{1, -3, 0, 0}, e), Reject::OutOfRange);
  EXPECT_EQ(validate(Command{1, 100, kNan, 0}, e), Reject::NotFinite);
  EXPECT_EQ(validate(Command{1, 100, 0, kInf}, e), Reject::NotFinite);
  EXPECT_EQ(validate(Command{77, 100, 1, 0}, e), Reject::UnknownId);
  EXPECT_EQ(validate(Command{1, 50, 1, 0}, e), Reject::StaleTick);
  EXPECT_EQ(validate(Command{1, 80, 1, 0}, e), Reject::Ok);  // 20 behind: still accepted
  EXPECT_EQ(validate(Command{1, 121, 1, 0}, e), Reject::FutureTick);
  EXPECT_EQ(validate(Command{1, 120, 1, 0}, e), Reject::Ok);
  EXPECT_EQ(validate(Command{1, -5, 1, 0}, e), Reject::OutOfRange);
  // Before the run starts, no tick checks.
  EXPECT_EQ(validate(Command{1, 100000, 1, 0}, edge(-1)), Reject::Ok);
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
  EXPECT_EQ(validate(c, e), Reject::Ok);
  Claim b = c;
  b.uav_id = 101;
  EXPECT_EQ(validate(b, e), Reject::WrongRole);
  b = c;
  b.target_id = 999;
  EXPECT_EQ(validate(b, e), Reject::UnknownId);
  b = c;
  b.target_id = 3;  // a mission UAV as a target
  EXPECT_EQ(validate(b, e), Reject::WrongRole);
  b = c;
  b.cost = kNan;
  EXPECT_EQ(validate(b, e), Reject::NotFinite);
  b = c;
  b.slot_position = Vec2(1e6, 0);
  EXPECT_EQ(validate(b, e), Reject::OutOfArena);
  b = c;
  b.slot = -7;
  EXPECT_EQ(validate(b, e), Reject::OutOfRange);
  b = c;
  b.escape_mode = 9;
  EXPECT_EQ(validate(b, e), Reject::OutOfRange);
  b = c;
  b.target_id = b.cluster = b.slot = -1;  // no target
  EXPECT_EQ(validate(b, e), Reject::Ok);
}

TEST(Validate, ClaimCandidates) {
  const Edge e = edge();
  Claim c;
  c.uav_id = 2;
  c.tick = 100;
  c.candidates.push_back(Claim::SlotCost{101, 0, 3.5});
  EXPECT_EQ(validate(c, e), Reject::Ok);
  c.candidates[0].cost = kNan;
  EXPECT_EQ(validate(c, e), Reject::NotFinite);
  c.candidates[0] = Claim::SlotCost{4, 0, 1.0};  // a mission UAV as a cluster
  EXPECT_EQ(validate(c, e), Reject::WrongRole);
  c.candidates.assign(257, Claim::SlotCost{101, 0, 1.0});
  EXPECT_EQ(validate(c, e), Reject::Oversized);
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
  EXPECT_EQ(validate(b, e), Reject::Ok);
  Bid x = b;
  x.price = kInf;
  EXPECT_EQ(validate(x, e), Reject::NotFinite);
  x = b;
  x.uav_id = 101;
  EXPECT_EQ(validate(x, e), Reject::WrongRole);
  x = b;
  x.prices[0].cluster_key = 999;
  EXPECT_EQ(validate(x, e), Reject::UnknownId);
  x = b;
  x.prices[0].price = kNan;
  EXPECT_EQ(validate(x, e), Reject::NotFinite);
  x = b;
  x.slot = -3;
  EXPECT_EQ(validate(x, e), Reject::OutOfRange);
  x = b;
  x.tick = 500;
  EXPECT_EQ(validate(x, e), Reject::FutureTick);
}

TEST(Validate, Perception) {
  const Edge e = edge();
  Perception pe;
  pe.uav_id = 4;
  pe.tick = 100;
  pe.position = Vec2(199.5, -0.5);  // noise at a wall is fine
  pe.targets.push_back(TargetObservation{102, 100, Vec2(10, 10), Vec2(1, 1)});
  EXPECT_EQ(validate(pe, e), Reject::Ok);
  Perception b = pe;
  b.position = Vec2(kInf, 0);
  EXPECT_EQ(validate(b, e), Reject::NotFinite);
  b = pe;
  b.position = Vec2(-300, 0);
  EXPECT_EQ(validate(b, e), Reject::OutOfArena);
  b = pe;
  b.targets.assign(4, pe.targets[0]);  // more targets than the run has
  EXPECT_EQ(validate(b, e), Reject::Oversized);
  b = pe;
  b.targets[0].target_id = 5;
  EXPECT_EQ(validate(b, e), Reject::WrongRole);
  b = pe;
  b.targets[0].stamp_tick = 101;
  EXPECT_EQ(validate(b, e), Reject::FutureTick);
  b = pe;
  b.targets[0].velocity = Vec2(kNan, 0);
  EXPECT_EQ(validate(b, e), Reject::NotFinite);
  b = pe;
  b.uav_id = 77;
  EXPECT_EQ(validate(b, e), Reject::UnknownId);
  // Its claim in short (ClaimSummary) gets the claim's checks.
  b = pe;
  b.claim.target_id = 101;
  b.claim.cluster = 101;
  b.claim.slot = 2;
  b.claim.cost = 14.5;
  EXPECT_EQ(validate(b, e), Reject::Ok);
  Perception c = b;
  c.claim.cost = kInf;
  EXPECT_EQ(validate(c, e), Reject::NotFinite);
  c = b;
  c.claim.target_id = 999;
  EXPECT_EQ(validate(c, e), Reject::UnknownId);
  c = b;
  c.claim.cluster = 3;  // a mission UAV as a cluster key
  EXPECT_EQ(validate(c, e), Reject::WrongRole);
  c = b;
  c.claim.slot = 256;
  EXPECT_EQ(validate(c, e), Reject::OutOfRange);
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
  EXPECT_EQ(validate(f, 3, e), Reject::Ok);
  EXPECT_EQ(validate(f, 4, e), Reject::UnknownId);  // not this receiver's frame
  SensorFrame b = f;
  b.heading = kNan;
  EXPECT_EQ(validate(b, 3, e), Reject::NotFinite);
  b = f;
  b.uavs.push_back(Detection{3, Vec2(1, 1), Vec2(0, 0)});  // itself
  EXPECT_EQ(validate(b, 3, e), Reject::OutOfRange);
  b = f;
  b.uavs[0].uav_id = 101;
  EXPECT_EQ(validate(b, 3, e), Reject::WrongRole);
  b = f;
  b.obstacles[0].radius = -1;
  EXPECT_EQ(validate(b, 3, e), Reject::OutOfRange);
  b = f;
  b.obstacles[0].obstacle_id = 16;
  EXPECT_EQ(validate(b, 3, e), Reject::UnknownId);
  b = f;
  b.obstacles.assign(16, f.obstacles[0]);
  EXPECT_EQ(validate(b, 3, e), Reject::Oversized);
  b = f;
  b.tick = 10;
  EXPECT_EQ(validate(b, 3, e), Reject::StaleTick);
}

TEST(Validate, Clock) {
  const Edge e = edge();
  EXPECT_EQ(validate_clock(101, {1, 2, 3, 101}, e), Reject::Ok);
  EXPECT_EQ(validate_clock(-1, {1}, e), Reject::OutOfRange);
  EXPECT_EQ(validate_clock(10, {1}, e), Reject::StaleTick);
  EXPECT_EQ(validate_clock(101, {1, 77}, e), Reject::UnknownId);
  EXPECT_EQ(validate_clock(101, {2, 1}, e), Reject::OutOfRange);  // not ascending
  EXPECT_EQ(validate_clock(101, std::vector<int>(13, 1), e), Reject::Oversized);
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
