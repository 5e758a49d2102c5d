// The world core without DDS: kinematics (1)-(2), placement from the seed,
// sensors, dynamic obstacles, the referee (captures, landing, collisions,
// timeout, lost UAVs), claim bookkeeping and the run's outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "roundup/world/report.hpp"
#include "roundup/world/world.hpp"
#include "world_impl.hpp"

namespace roundup::world {
namespace {

using nlohmann::json;

// --- helpers ------------------------------------------------------------------

/// No obstacles, no noise: geometry in the tests is exact.
Params bare(int n, int m) {
  Params p;
  p.uav.count = n;
  p.target.count = m;
  p.obstacles.static_count = 0;
  p.obstacles.dynamic_count = 0;
  p.noise.heading_sigma_deg = 0;
  p.noise.position_sigma = 0;
  p.noise.relative_sigma = 0;
  p.noise.velocity_sigma = 0;
  return p;
}

std::map<int, Command> hover(const World& w) {
  std::map<int, Command> cmds;
  for (int id : w.live_ids()) cmds[id] = Command{id, w.tick(), 0.0, 0.0};
  return cmds;
}

std::map<int, Command> cruise(const World& w) {
  std::map<int, Command> cmds;
  for (int id : w.live_ids())
    cmds[id] = is_target_id(id) ? Command{id, w.tick(), 3.0, -0.1} : Command{id, w.tick(), 5.0, 0.2};
  return cmds;
}

Vec2 at_bearing(const Vec2& c, double deg, double r) {
  return c + r * Vec2(std::cos(deg2rad(deg)), std::sin(deg2rad(deg)));
}

/// Puts mission UAVs 1..3 on a ring of radius r around `c`, 120 deg apart.
void ring(World& w, const Vec2& c, double r, std::vector<int> ids = {1, 2, 3}) {
  for (std::size_t k = 0; k < ids.size(); ++k)
    w.set_pose(ids[k], at_bearing(c, 90.0 + 120.0 * static_cast<double>(k), r), 0.0);
}

std::vector<Event> events_of(const std::vector<Event>& all, const std::string& kind) {
  std::vector<Event> out;
  for (const Event& e : all)
    if (e.kind == kind) out.push_back(e);
  return out;
}

int count_of(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + needle.size())) ++n;
  return n;
}

/// Minimal XML well-formedness: every tag closed in order, quotes balanced
/// inside tags, no bare '&'.
bool well_formed_xml(const std::string& s, std::string& why) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", i);
      if (e == std::string::npos) return why = "open comment", false;
      i = e + 3;
      continue;
    }
    bool in_quote = false;
    std::size_t e = i + 1;
    for (; e < s.size(); ++e) {
      if (s[e] == '"') in_quote = !in_quote;
      if (!in_quote && s[e] == '>') break;
      if (!in_quote && s[e] == '<') return why = "'<' inside a tag at " + std::to_string(e), false;
    }
    if (e >= s.size()) return why = "unterminated tag", false;
    const std::string tag = s.substr(i + 1, e - i - 1);
    if (tag.empty()) return why = "empty tag", false;
    if (tag[0] == '?') {
    } else if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return why = "closing </" + name + "> does not match", false;
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
    }
    i = e + 1;
  }
  if (!stack.empty()) return why = "unclosed <" + stack.back() + ">", false;
  for (std::size_t a = s.find('&'); a != std::string::npos; a = s.find('&', a + 1)) {
    const std::size_t semi = s.find(';', a);
    if (semi == std::string::npos || semi - a > 6) return why = "bare '&'", false;
  }
  return true;
}

// --- kinematics (1)-(2) ---------------------------------------------------------

TEST(Kinematics, StraightLine) {
  Vec2 p(10, 20);
  double h = 0;
  integrate_unicycle(p, h, 10.0, 0.0, 0.0, 0.1);
  EXPECT_NEAR(p.x(), 11.0, 1e-12);
  EXPECT_NEAR(p.y(), 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(h, 0.0);
  h = kPi / 2;
  integrate_unicycle(p, h, 4.0, 0.0, 0.0, 0.5);
  EXPECT_NEAR(p.x(), 11.0, 1e-12);
  EXPECT_NEAR(p.y(), 22.0, 1e-12);
}

TEST(Kinematics, QuarterTurnWithOmega) {
  // omega = (pi/2) / 10 s: after 100 ticks of 0.1 s the heading is pi/2 and
  // the body has flown a quarter circle of radius v / omega.
  const double v = 5.0;
  const double omega = (kPi / 2) / 10.0;
  const double R = v / omega;
  Vec2 p(0, 0);
  double h = 0;
  for (int k = 0; k < 100; ++k) integrate_unicycle(p, h, v, omega, 0.0, 0.1);
  EXPECT_NEAR(h, kPi / 2, 1e-9);
  // Explicit Euler on the pre-step heading: error of order v * dt.
  EXPECT_NEAR(p.x(), R, 0.5);
  EXPECT_NEAR(p.y(), R, 0.5);
  // The first step uses the pre-step heading exactly.
  Vec2 q(0, 0);
  double hq = 0;
  integrate_unicycle(q, hq, v, omega, 0.0, 0.1);
  EXPECT_NEAR(q.x(), 0.5, 1e-12);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  EXPECT_NEAR(hq, omega * 0.1, 1e-12);
}

TEST(Kinematics, PerturbationShiftsDirectionNotHeading) {
  Vec2 p(0, 0);
  double h = 0;
  integrate_unicycle(p, h, 10.0, 0.0, 0.1, 0.1);
  EXPECT_NEAR(p.x(), std::cos(0.1), 1e-12);
  EXPECT_NEAR(p.y(), std::sin(0.1), 1e-12);
  EXPECT_DOUBLE_EQ(h, 0.0);
}

TEST(Kinematics, HeadingIsWrapped) {
  Vec2 p(0, 0);
  double h = kPi - 0.01;
  integrate_unicycle(p, h, 1.0, 1.0, 0.0, 0.1);  // +0.1 rad
  EXPECT_NEAR(h, -kPi + 0.09, 1e-12);
}

TEST(Saturation, ClipsSpeedAndTurnRate) {
  double v = 15, w = 0.5;
  EXPECT_TRUE(saturate_command(v, w, 10.0, 5.0));
  EXPECT_DOUBLE_EQ(v, 10.0);
  EXPECT_DOUBLE_EQ(w, 0.5);  // 0.5 <= 10 / 5

  v = 4, w = -3;
  EXPECT_TRUE(saturate_command(v, w, 10.0, 5.0));
  EXPECT_DOUBLE_EQ(v, 4.0);
  EXPECT_DOUBLE_EQ(w, -0.8);

  v = -2, w = 1;
  EXPECT_TRUE(saturate_command(v, w, 10.0, 5.0));
  EXPECT_DOUBLE_EQ(v, 0.0);
  EXPECT_DOUBLE_EQ(w, 0.0);  // no turning on the spot

  v = 6, w = 1;
  EXPECT_FALSE(saturate_command(v, w, 10.0, 5.0));
  EXPECT_DOUBLE_EQ(v, 6.0);
  EXPECT_DOUBLE_EQ(w, 1.0);

  v = std::nan(""), w = 0.1;
  EXPECT_TRUE(saturate_command(v, w, 10.0, 5.0));
  EXPECT_DOUBLE_EQ(v, 0.0);
  EXPECT_DOUBLE_EQ(w, 0.0);
}

// --- placement ------------------------------------------------------------------

TEST(Placement, IdsAndRoster) {
  World w(Params{});
  ASSERT_EQ(w.roster().size(), 12u);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(w.roster()[i].uav_id, i + 1);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(w.roster()[9 + j].uav_id, 101 + j);
    EXPECT_EQ(w.roster()[9 + j].role, Role::Target);
  }
  EXPECT_EQ(w.obstacles().size(), 15u);
  EXPECT_EQ(w.live_ids().size(), 12u);
  EXPECT_EQ(w.tick(), 0);
  EXPECT_EQ(w.trajectory().size(), 12u);  // tick 0 recorded
}

/// Smallest surface gap between a body at its start and a dynamic obstacle
/// moving at its drawn velocity over the next `lead` s (steps of 0.1 s);
/// infinite for a static one.
double path_gap(const Body& b, const Obstacle& o, double lead) {
  double gap = INFINITY;
  for (int s = 1; o.dynamic && s * 0.1 <= lead + 1e-9; ++s)
    gap = std::min(gap, (b.position - (o.position + o.velocity * (0.1 * s))).norm() - o.radius - b.radius);
  return gap;
}

TEST(Placement, DefaultParamsRespectClearancesForSeeds1To20) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Params p;
    p.seed = seed;
    World w(p);
    const auto& obs = w.obstacles();
    int dynamic = 0;
    for (std::size_t a = 0; a < obs.size(); ++a) {
      dynamic += obs[a].dynamic;
      EXPECT_GE(obs[a].position.x(), p.start.min);
      EXPECT_LE(obs[a].position.x(), p.start.max);
      EXPECT_GE(obs[a].position.y(), p.start.min);
      EXPECT_LE(obs[a].position.y(), p.start.max);
      for (std::size_t b = a + 1; b < obs.size(); ++b)
        EXPECT_GE((obs[a].position - obs[b].position).norm(), obs[a].radius + obs[b].radius);
    }
    EXPECT_EQ(dynamic, 10);
    for (const Body& b : w.bodies()) {
      EXPECT_GE(b.position.x(), p.start.min);
      EXPECT_LE(b.position.x(), p.start.max);
      EXPECT_GE(b.position.y(), p.start.min);
      EXPECT_LE(b.position.y(), p.start.max);
      for (const Obstacle& o : obs)
        EXPECT_GE((b.position - o.position).norm() - o.radius - b.radius, p.start.clearance - 1e-9);
      // start.dynamic_lead: clear of each dynamic obstacle's next 3 s too.
      for (const Obstacle& o : obs)
        EXPECT_GE(path_gap(b, o, p.start.dynamic_lead), p.start.clearance - 1e-9)
            << "body " << b.id << ", obstacle " << o.id;
      for (const Body& c : w.bodies()) {
        if (c.id <= b.id) continue;
        const double d = (b.position - c.position).norm();
        if (b.role == Role::Mission && c.role == Role::Mission) {
          EXPECT_GE(d - 2 * p.uav.radius, p.start.clearance - 1e-9);
        } else if (b.role == Role::Mission && c.role == Role::Target) {
          EXPECT_GE(d, 30.0);
        } else if (b.role == Role::Target && c.role == Role::Target) {
          EXPECT_GE(d, 1.5 * p.allocation.r_form);  // dispersed by default
        }
      }
    }
  }
}

// Without the lead, starts do land in a dynamic obstacle's way (so the check
// above is what keeps them out, not luck).
TEST(Placement, WithoutDynamicLeadSomeStartLiesInADynamicObstaclesPath) {
  int in_path = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    Params p;
    p.seed = seed;
    p.start.dynamic_lead = 0.0;
    World w(p);
    for (const Body& b : w.bodies())
      for (const Obstacle& o : w.obstacles()) in_path += path_gap(b, o, 3.0) < p.start.clearance;
  }
  EXPECT_GT(in_path, 0);
}

/// Single-linkage clusters of the target starts at threshold r_form.
std::vector<int> clusters(const World& w, double r_form) {
  std::vector<Vec2> t;
  for (const Body& b : w.bodies())
    if (b.role == Role::Target) t.push_back(b.position);
  std::vector<int> label(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) label[i] = static_cast<int>(i);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < t.size(); ++i)
      for (std::size_t j = 0; j < t.size(); ++j)
        if ((t[i] - t[j]).norm() < r_form && label[j] < label[i]) {
          label[i] = label[j];
          changed = true;
        }
  }
  return label;
}

TEST(Placement, TargetStartsMatchTheEscapeMode) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Params p;
    p.seed = seed;
    p.target.escape = EscapeMode::Dispersed;
    EXPECT_EQ(clusters(World(p), p.allocation.r_form), (std::vector<int>{0, 1, 2}));

    p.target.escape = EscapeMode::Formation;
    World f(p);
    EXPECT_EQ(clusters(f, p.allocation.r_form), (std::vector<int>{0, 0, 0}));
    // Three targets: a triangle with formation_spacing sides.
    for (int a = 101; a <= 103; ++a)
      for (int b = a + 1; b <= 103; ++b)
        EXPECT_NEAR((f.body(a).position - f.body(b).position).norm(), p.target.formation_spacing, 1e-9);

    p.target.escape = EscapeMode::Group;  // default sub-groups {2, 1}
    EXPECT_EQ(clusters(World(p), p.allocation.r_form), (std::vector<int>{0, 0, 2}));

    p.target.count = 5;
    p.target.groups = {3, 2};
    EXPECT_EQ(clusters(World(p), p.allocation.r_form), (std::vector<int>{0, 0, 0, 3, 3}));
  }
}

TEST(Placement, TargetsStayAwayFromMissionUavs) {
  for (auto mode : {EscapeMode::Dispersed, EscapeMode::Formation, EscapeMode::Group}) {
    Params p;
    p.target.escape = mode;
    World w(p);
    for (const Body& t : w.bodies())
      for (const Body& m : w.bodies())
        if (t.role == Role::Target && m.role == Role::Mission) {
          EXPECT_GE((t.position - m.position).norm(), 30.0);
        }
  }
}

TEST(Placement, FailureNamesWhatDidNotFit) {
  Params p;
  p.uav.count = 400;
  try {
    World w(p);
    FAIL() << "placement of 400 UAVs should fail";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot place 400 mission UAVs with clearance 5 m in [20,180]^2 among 15 obstacles, each start "
                        "also clear of the dynamic obstacles' next 3 s (start.dynamic_lead)"),
              std::string::npos)
        << what;
  }
  Params q;
  q.target.escape = EscapeMode::Group;
  q.target.groups = {1, 1};
  EXPECT_THROW(World{q}, std::runtime_error);  // sums to 2, not 3
}

// --- determinism and sensors ------------------------------------------------------

void expect_same_frames(const std::vector<SensorFrame>& a, const std::vector<SensorFrame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].uav_id, b[i].uav_id);
    EXPECT_EQ(a[i].tick, b[i].tick);
    EXPECT_EQ(a[i].position, b[i].position);
    EXPECT_EQ(a[i].heading, b[i].heading);
    ASSERT_EQ(a[i].targets.size(), b[i].targets.size());
    ASSERT_EQ(a[i].uavs.size(), b[i].uavs.size());
    ASSERT_EQ(a[i].obstacles.size(), b[i].obstacles.size());
    for (std::size_t k = 0; k < a[i].targets.size(); ++k) {
      EXPECT_EQ(a[i].targets[k].uav_id, b[i].targets[k].uav_id);
      EXPECT_EQ(a[i].targets[k].position, b[i].targets[k].position);
      EXPECT_EQ(a[i].targets[k].velocity, b[i].targets[k].velocity);
    }
    for (std::size_t k = 0; k < a[i].obstacles.size(); ++k)
      EXPECT_EQ(a[i].obstacles[k].position, b[i].obstacles[k].position);
  }
}

TEST(World, SameParamsGiveTheSameRun) {
  Params p;
  p.seed = 7;
  World a(p);
  World b(p);
  for (int k = 0; k < 50; ++k) {
    const auto fa = a.sense();
    expect_same_frames(fa, b.sense());
    expect_same_frames(fa, a.sense());  // asking twice in a tick changes nothing
    a.step(cruise(a));
    b.step(cruise(b));
  }
  ASSERT_EQ(a.trajectory().size(), b.trajectory().size());
  for (std::size_t i = 0; i < a.trajectory().size(); ++i) {
    EXPECT_EQ(a.trajectory()[i].id, b.trajectory()[i].id);
    EXPECT_EQ(a.trajectory()[i].position, b.trajectory()[i].position);
    EXPECT_EQ(a.trajectory()[i].heading, b.trajectory()[i].heading);
  }
  EXPECT_EQ(a.summary_json(), b.summary_json());

  // A copy is an independent world with the same future.
  World c = a;
  c.step(cruise(c));
  a.step(cruise(a));
  EXPECT_EQ(c.bodies()[0].position, a.bodies()[0].position);
  EXPECT_EQ(c.tick(), a.tick());
}

TEST(World, DifferentSeedDiffers) {
  Params p;
  p.seed = 1;
  World a(p);
  p.seed = 2;
  World b(p);
  EXPECT_NE(a.bodies()[0].position, b.bodies()[0].position);
  EXPECT_NE(a.obstacles()[0].position, b.obstacles()[0].position);
  EXPECT_NE(a.sense()[0].position, b.sense()[0].position);
}

TEST(Sense, RangesRolesAndOwnPose) {
  Params p = bare(2, 1);
  p.obstacles.static_count = 1;
  World w(p);
  w.set_pose(1, Vec2(50, 50), 0.3);
  w.set_pose(2, Vec2(150, 150), 0.0);
  w.set_pose(101, Vec2(109, 50), 1.0);  // 59 m from uav 1
  const Obstacle o = w.obstacles()[0];
  const auto frames = w.sense();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].uav_id, 1);
  EXPECT_EQ(frames[2].uav_id, 101);
  EXPECT_EQ(frames[0].position, Vec2(50, 50));
  EXPECT_NEAR(frames[0].heading, 0.3, deg2rad(5));  // own heading noise: 1 deg sigma
  ASSERT_EQ(frames[0].targets.size(), 1u);          // 59 m < 60 m
  EXPECT_EQ(frames[0].targets[0].uav_id, 101);
  EXPECT_EQ(frames[0].targets[0].position, Vec2(109, 50));
  EXPECT_TRUE(frames[0].uavs.empty());  // uav 2 is 141 m away
  EXPECT_TRUE(frames[2].uavs.empty());  // a target senses only 40 m
  EXPECT_TRUE(frames[2].targets.empty());
  // Obstacles by their surface.
  const bool near1 = (o.position - Vec2(50, 50)).norm() - o.radius <= p.uav.sensing_range;
  EXPECT_EQ(frames[0].obstacles.size(), near1 ? 1u : 0u);
  if (near1) {
    EXPECT_EQ(frames[0].obstacles[0].radius, o.radius);
    EXPECT_FALSE(frames[0].obstacles[0].dynamic);
  }
}

// --- dynamic obstacles ----------------------------------------------------------

TEST(DynamicObstacles, StayInTheArenaAndBounceOver1000Steps) {
  Params p = bare(0, 0);
  p.obstacles.dynamic_count = 10;
  p.obstacles.dynamic_v_lo = 3.0;  // always pushing to the upper right
  p.obstacles.dynamic_v_hi = 6.0;
  p.time.t_max = 1000.0;
  World w(p);
  std::vector<bool> bounced(10, false);
  for (int k = 0; k < 1000; ++k) {
    w.step({});
    ASSERT_FALSE(w.finished());
    for (std::size_t i = 0; i < w.obstacles().size(); ++i) {
      const Obstacle& o = w.obstacles()[i];
      ASSERT_GE(o.position.x(), o.radius - 1e-9);
      ASSERT_LE(o.position.x(), p.arena.width - o.radius + 1e-9);
      ASSERT_GE(o.position.y(), o.radius - 1e-9);
      ASSERT_LE(o.position.y(), p.arena.height - o.radius + 1e-9);
      if (o.velocity.x() < 0 || o.velocity.y() < 0) bounced[i] = true;
    }
  }
  for (std::size_t i = 0; i < bounced.size(); ++i) EXPECT_TRUE(bounced[i]) << "obstacle " << i;
}

TEST(DynamicObstacles, VelocityRedrawnEveryPeriod) {
  Params p = bare(0, 0);
  p.obstacles.dynamic_count = 3;
  p.time.t_max = 100;
  World w(p);
  const Vec2 v0 = w.obstacles()[0].velocity;
  for (int k = 0; k < 19; ++k) w.step({});
  EXPECT_EQ(w.obstacles()[0].velocity, v0);  // unless it bounced: starts are >= 20 m in
  w.step({});
  w.step({});  // the redraw happens at the start of the step from tick 20
  EXPECT_NE(w.obstacles()[0].velocity, v0);
  const Vec2 v1 = w.obstacles()[0].velocity;
  EXPECT_GE(v1.x(), p.obstacles.dynamic_v_lo);
  EXPECT_LE(v1.x(), p.obstacles.dynamic_v_hi);
}

// --- referee ----------------------------------------------------------------------

TEST(Referee, HoldModeCaptureAfterTHold) {
  Params p = bare(3, 1);
  World w(p);
  const Vec2 c(100, 100);
  w.set_pose(101, c, 0.0);
  ring(w, c, 10.0);
  // Enclosed from the first refereed tick (1); held 2 s => captured at tick 21.
  for (int k = 0; k < 20; ++k) w.step(hover(w));
  EXPECT_FALSE(w.status().targets.at(0).captured);
  EXPECT_EQ(w.state(), MissionState::Running);
  w.step(hover(w));
  const Status s = w.status();
  EXPECT_TRUE(s.targets.at(0).captured);
  EXPECT_EQ(s.targets.at(0).captured_tick, 21);
  EXPECT_EQ(w.state(), MissionState::Succeeded);
  EXPECT_EQ(s.reason, "all targets captured");
  const auto ev = w.take_new_events();
  const auto caps = events_of(ev, "capture");
  ASSERT_EQ(caps.size(), 1u);
  EXPECT_EQ(caps[0].uav_id, 101);
  EXPECT_EQ(json::parse(caps[0].detail)["pursuers"], json::array({1, 2, 3}));
  EXPECT_EQ(events_of(ev, "mission_end").size(), 1u);
  EXPECT_TRUE(w.take_new_events().empty());
  const json j = json::parse(w.summary_json());
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_NEAR(j["time_to_roundup"].get<double>(), 2.1, 1e-9);
  EXPECT_NEAR(j["capture_time"]["101"].get<double>(), 2.1, 1e-9);
  // Once ended, the world stands still.
  w.step(hover(w));
  EXPECT_EQ(w.tick(), 21);
}

TEST(Referee, HoldModeNeedsAllTargetsAtOnceAndLosesCaptures) {
  Params p = bare(3, 2);
  World w(p);
  const Vec2 c(60, 60);
  w.set_pose(101, c, 0.0);
  w.set_pose(102, Vec2(160, 160), 0.0);
  ring(w, c, 10.0);
  for (int k = 0; k < 25; ++k) w.step(hover(w));
  EXPECT_TRUE(w.status().targets.at(0).captured);
  EXPECT_FALSE(w.status().targets.at(1).captured);
  EXPECT_EQ(w.state(), MissionState::Running);
  // One pursuer leaves: the capture is lost.
  w.set_pose(3, Vec2(20, 180), 0.0);
  w.step(hover(w));
  EXPECT_FALSE(w.status().targets.at(0).captured);
  const auto ev = w.take_new_events();
  EXPECT_EQ(events_of(ev, "capture").size(), 1u);
  EXPECT_EQ(events_of(ev, "capture_lost").size(), 1u);
  const json j = json::parse(w.summary_json());
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_TRUE(j["time_to_roundup"].is_null());
  EXPECT_TRUE(j["capture_time"]["102"].is_null());
  EXPECT_NEAR(j["capture_time"]["101"].get<double>(), 2.1, 1e-9);  // the first capture
}

// A target whose process is lost hovers until it is removed; the agents
// drop it at once, so a ring round it is chance and is not a capture (seen
// in system.faults.kill_target: pursuers passing a hovering lost target
// "captured" it 1.2 s after it was lost). Once removed it no longer counts.
TEST(Referee, ALostTargetIsNotCaptured) {
  Params p = bare(3, 2);
  p.runtime.lost_remove_after = 5.0;
  World w(p);
  const Vec2 c(60, 60);
  w.set_pose(101, c, 0.0);
  w.set_pose(102, Vec2(160, 160), 0.0);
  ring(w, c, 10.0);
  w.mark_lost(101, "killed");
  for (int k = 0; k < 40; ++k) w.step(hover(w));
  EXPECT_FALSE(w.status().targets.at(0).captured);
  EXPECT_TRUE(events_of(w.take_new_events(), "capture").empty());
  const json j = json::parse(w.summary_json());
  EXPECT_TRUE(j["capture_time"]["101"].is_null());
}

TEST(Referee, LandModeRemovesCapturedTargetsOneByOne) {
  Params p = bare(3, 2);
  p.mission.on_capture = OnCapture::Land;
  World w(p);
  const Vec2 c1(60, 60), c2(150, 150);
  w.set_pose(101, c1, 0.0);
  w.set_pose(102, c2, 0.0);
  ring(w, c1, 10.0);
  for (int k = 0; k < 21; ++k) w.step(hover(w));
  EXPECT_TRUE(w.body(101).landed);
  EXPECT_FALSE(w.body(101).alive);
  EXPECT_EQ(w.state(), MissionState::Running);
  EXPECT_EQ(w.live_ids(), (std::vector<int>{1, 2, 3, 102}));
  for (const SensorFrame& f : w.sense()) {
    EXPECT_NE(f.uav_id, 101);
    for (const Detection& d : f.targets) EXPECT_NE(d.uav_id, 101);
  }
  EXPECT_EQ(events_of(w.take_new_events(), "target_landed").size(), 1u);
  // The pursuers are free for the other target.
  ring(w, c2, 10.0);
  for (int k = 0; k < 21; ++k) w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Succeeded);
  const json j = json::parse(w.summary_json());
  EXPECT_NEAR(j["time_to_roundup"].get<double>(), 4.2, 1e-9);
  EXPECT_NEAR(j["capture_time"]["101"].get<double>(), 2.1, 1e-9);
  EXPECT_NEAR(j["capture_time"]["102"].get<double>(), 4.2, 1e-9);
}

TEST(Referee, UavCollisionFailsTheMission) {
  Params p = bare(3, 1);
  World w(p);
  w.set_pose(1, Vec2(100, 100), 0.0);
  w.set_pose(2, Vec2(101.5, 100), 0.0);  // 1.5 m < 1 + 1
  w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Failed);
  EXPECT_EQ(w.status().reason, "collision");
  const auto col = events_of(w.take_new_events(), "collision");
  ASSERT_EQ(col.size(), 1u);
  EXPECT_EQ(json::parse(col[0].detail)["kind"], "uav_uav");
  const json j = json::parse(w.summary_json());
  EXPECT_EQ(j["collisions"]["uav_uav"], 1);
  EXPECT_EQ(j["collisions"]["total"], 1);
  EXPECT_LT(j["min_clearance"]["uav_uav"].get<double>(), 0.0);
}

TEST(Referee, UavInsideAnObstacleFailsTheMission) {
  Params p = bare(3, 1);
  p.obstacles.static_count = 1;
  World w(p);
  w.set_pose(2, w.obstacles()[0].position + Vec2(5, 0), 0.0);
  w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Failed);
  const auto col = events_of(w.take_new_events(), "collision");
  ASSERT_EQ(col.size(), 1u);
  EXPECT_EQ(col[0].uav_id, 2);
  EXPECT_EQ(json::parse(col[0].detail)["kind"], "uav_obstacle");
}

TEST(Referee, TargetHittingAnObstacleIsCountedOncePerEpisodeAndDoesNotFail) {
  Params p = bare(3, 1);
  p.obstacles.static_count = 1;
  World w(p);
  w.set_pose(101, w.obstacles()[0].position + Vec2(3, 0), 0.0);
  for (int k = 0; k < 10; ++k) w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Running);
  const auto col = events_of(w.take_new_events(), "collision");
  ASSERT_EQ(col.size(), 1u);
  EXPECT_EQ(json::parse(col[0].detail)["kind"], "target_obstacle");
  // Out and back in: a second episode.
  w.set_pose(101, Vec2(10, 10), 0.0);
  w.step(hover(w));
  w.set_pose(101, w.obstacles()[0].position + Vec2(3, 0), 0.0);
  w.step(hover(w));
  EXPECT_EQ(events_of(w.take_new_events(), "collision").size(), 1u);
  EXPECT_EQ(json::parse(w.summary_json())["collisions"]["target_obstacle"], 2);
}

TEST(Referee, TimeoutFails) {
  Params p = bare(3, 1);
  p.time.t_max = 1.0;
  World w(p);
  for (int k = 0; k < 9; ++k) w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Running);
  w.step(hover(w));
  EXPECT_EQ(w.state(), MissionState::Failed);
  EXPECT_EQ(w.status().reason, "timeout");
  EXPECT_EQ(w.tick(), 10);
  EXPECT_TRUE(w.finished());
}

TEST(Referee, LostUavHoversThenIsRemoved) {
  Params p = bare(3, 1);
  p.runtime.lost_remove_after = 5.0;
  World w(p);
  w.set_pose(1, Vec2(50, 50), 0.0);
  w.set_pose(2, Vec2(60, 50), 0.0);
  w.mark_lost(2, "process exited");
  EXPECT_EQ(w.live_ids(), (std::vector<int>{1, 3, 101}));
  std::map<int, Command> cmds = hover(w);
  cmds[2] = Command{2, 0, 8.0, 0.0};  // ignored: it hovers
  for (int k = 0; k < 49; ++k) {
    cmds[1].tick = cmds[2].tick = w.tick();
    w.step(cmds);
  }
  EXPECT_EQ(w.body(2).position, Vec2(60, 50));
  EXPECT_TRUE(w.body(2).alive);
  // Still physically there: seen by uav 1, but gets no frame of its own.
  const auto frames = w.sense();
  for (const SensorFrame& f : frames) EXPECT_NE(f.uav_id, 2);
  bool seen = false;
  for (const Detection& d : frames.at(0).uavs) seen = seen || d.uav_id == 2;
  EXPECT_TRUE(seen);
  w.step(cmds);  // 5 s after being lost
  EXPECT_FALSE(w.body(2).alive);
  const auto ev = w.take_new_events();
  EXPECT_EQ(events_of(ev, "uav_lost").size(), 1u);
  ASSERT_EQ(events_of(ev, "uav_removed").size(), 1u);
  EXPECT_EQ(events_of(ev, "uav_removed")[0].tick, 50);
  const json j = json::parse(w.summary_json());
  EXPECT_EQ(j["uavs_lost"], json::array({2}));
  EXPECT_EQ(w.state(), MissionState::Running);
  // Losing the others ends the mission.
  w.mark_lost(1, "killed");
  w.mark_lost(3, "killed");
  EXPECT_EQ(w.state(), MissionState::Failed);
  EXPECT_EQ(w.status().reason, "no mission UAVs left");
}

TEST(Referee, StaleAndSaturatedCommandsAreCounted) {
  Params p = bare(2, 1);
  World w(p);
  w.step({});  // nobody sent anything: three stale commands
  std::map<int, Command> cmds;
  cmds[1] = Command{1, w.tick(), 50.0, 0.0};  // saturated to v_max
  w.step(cmds);
  w.step({});                                                             // uav 1 holds its (saturated) command
  EXPECT_NEAR((w.body(1).position - w.body(1).start).norm(), 2.0, 1e-9);  // 2 ticks at 10 m/s
  const json j = json::parse(w.summary_json());
  const auto& ids = j["per_uav"]["id"];
  ASSERT_EQ(ids, json::array({1, 2, 101}));
  EXPECT_EQ(j["per_uav"]["stale_commands"], json::array({2, 3, 3}));
  EXPECT_EQ(j["per_uav"]["saturated_commands"], json::array({2, 0, 0}));
  EXPECT_NEAR(j["per_uav"]["path_length"][0].get<double>(), 2.0, 1e-6);
}

TEST(Referee, BodiesAreKeptInsideTheArena) {
  Params p = bare(1, 1);
  World w(p);
  w.set_pose(1, Vec2(1.5, 100), kPi);  // flying into the x = 0 wall
  std::map<int, Command> cmds{{1, Command{1, 0, 10.0, 0.0}}};
  for (int k = 0; k < 5; ++k) w.step(cmds);
  EXPECT_DOUBLE_EQ(w.body(1).position.x(), p.uav.radius);
  EXPECT_GE(json::parse(w.summary_json())["per_uav"]["wall_contacts"][0].get<int>(), 4);
}

// --- claims -------------------------------------------------------------------------

Claim claim(int uav, int64_t tick, uint64_t digest, int target, int cluster, int slot) {
  Claim c;
  c.uav_id = uav;
  c.tick = tick;
  c.allocation_digest = digest;
  c.target_id = target;
  c.cluster = cluster;
  c.slot = slot;
  return c;
}

TEST(Claims, AgreementAndSwitchesAreCounted) {
  Params p = bare(3, 2);
  World w(p);
  // tick 0: all agree.
  w.record_claim(claim(1, 0, 7, 101, 0, 0));
  w.record_claim(claim(2, 0, 7, -1, -1, -1));
  w.record_claim(claim(3, 0, 7, 102, 1, 0));
  // tick 1: uav 3 computed a different allocation.
  w.record_claim(claim(1, 1, 7, 102, 1, 1));
  w.record_claim(claim(2, 1, 7, 101, 0, 0));
  w.record_claim(claim(3, 1, 8, 102, 1, 0));
  // tick 2: same digest, but two UAVs on one slot.
  w.record_claim(claim(1, 2, 7, -1, -1, -1));
  w.record_claim(claim(2, 2, 7, 101, 0, 0));
  w.record_claim(claim(3, 2, 7, 101, 0, 0));
  // tick 3: uav 3 is missing - not checked.
  w.record_claim(claim(1, 3, 7, 102, 1, 1));
  w.record_claim(claim(2, 3, 7, 101, 0, 0));
  EXPECT_EQ(w.body(1).assigned_target, 102);
  EXPECT_EQ(w.body(3).assigned_target, 101);

  json j = json::parse(w.summary_json());
  EXPECT_EQ(j["claim_agreement"]["ticks_checked"], 3);
  EXPECT_EQ(j["claim_agreement"]["ticks_agreed"], 1);
  EXPECT_NEAR(j["claim_agreement"]["rate"].get<double>(), 1.0 / 3.0, 1e-6);
  // uav 1: 101 -> 102 (switch) -> none -> 102 (not a switch); uav 2: none -> 101;
  // uav 3: 102 -> 102 -> 101 (switch).
  EXPECT_EQ(j["per_uav"]["switches"], json::array({1, 0, 1, 0, 0}));
  EXPECT_EQ(j["switches_total"], 2);
  EXPECT_EQ(events_of(w.take_new_events(), "allocation_switch").size(), 2u);

  // Once uav 3 is lost (at tick 4), ticks need only the others' claims.
  for (int k = 0; k < 4; ++k) w.step(hover(w));
  w.mark_lost(3, "killed");
  w.record_claim(claim(1, 4, 9, 101, 0, 0));
  w.record_claim(claim(2, 4, 9, 101, 0, 1));
  j = json::parse(w.summary_json());
  EXPECT_EQ(j["claim_agreement"]["ticks_checked"], 4);
  EXPECT_EQ(j["claim_agreement"]["ticks_agreed"], 2);
}

// Per radio component: a swarm split into {1, 2} and {3} agrees when each
// part agrees within itself, though their digests differ; a tick on which
// the graph changes starts the clock until every part agrees again.
TEST(Claims, AgreementPerRadioComponentAndTimeToAgreeAgain) {
  using detail::ClaimRec;
  const detail::Components split{{1, 2}, {3}}, whole{{1, 2, 3}};
  detail::ClaimsByTick claims;
  const auto rec = [](uint64_t digest, int cluster, int slot) {
    ClaimRec c;
    c.digest = digest;
    c.cluster = cluster;
    c.slot = slot;
    return c;
  };
  claims[0] = {{1, rec(7, 101, 0)}, {2, rec(7, 101, 1)}, {3, rec(9, 102, 0)}};  // split, each part agrees
  claims[1] = {{1, rec(7, 101, 0)}, {2, rec(7, 101, 1)}, {3, rec(9, 102, 0)}};  // joined: digests differ
  claims[2] = {{1, rec(8, 101, 0)}, {2, rec(8, 101, 0)}, {3, rec(8, 102, 0)}};  // one slot twice
  claims[3] = {{1, rec(8, 101, 0)}, {2, rec(8, 101, 1)}, {3, rec(8, 102, 0)}};  // agreed again
  claims[4] = {{1, rec(8, 101, 0)}, {2, rec(8, 101, 1)}};                       // incomplete: not checked
  const std::map<int64_t, bool> complete{{0, true}, {1, true}, {2, true}, {3, true}, {4, false}};
  const std::map<int64_t, detail::Components> graph{{0, split}, {1, whole}, {2, whole}, {3, whole}, {4, split}};
  const auto pc = detail::component_agreement(claims, complete, graph);
  EXPECT_EQ(pc.ticks_checked, 4);
  EXPECT_EQ(pc.ticks_agreed, 2);  // ticks 0 and 3
  EXPECT_EQ(pc.components_max, 2);
  EXPECT_EQ(pc.components_sum, 5);
  EXPECT_EQ(pc.graph_changes, 1);  // tick 1 (tick 4 is not checked)
  EXPECT_EQ(pc.reagree_ticks_max, 2);
  EXPECT_EQ(pc.not_reagreed, 0);
  // A change after which no tick agrees stays open.
  claims[5] = {{1, rec(8, 101, 0)}, {2, rec(5, 101, 1)}, {3, rec(8, 102, 0)}};
  auto complete2 = complete;
  complete2[5] = true;
  auto graph2 = graph;
  graph2[5] = split;
  const auto open = detail::component_agreement(claims, complete2, graph2);
  EXPECT_EQ(open.graph_changes, 2);
  EXPECT_EQ(open.not_reagreed, 1);
}

// --- outputs --------------------------------------------------------------------------

TEST(Outputs, SummaryHasEveryKey) {
  Params p;
  p.name = "unit";
  World w(p);
  for (int k = 0; k < 5; ++k) w.step(cruise(w));
  w.set_extra("wall_time_s", "1.25");
  w.set_extra("compute_per_tick", R"({"p50": 0.1, "p99": 0.3})");
  w.set_extra("note", "not json");
  const json j = json::parse(w.summary_json());
  for (const char* k : {"scenario", "seed", "method", "clock", "success", "outcome", "reason", "time_to_roundup",
                        "ticks", "sim_time", "capture_time", "collisions", "min_clearance", "per_uav", "switches_total",
                        "path_length_mean", "claim_agreement", "uavs_lost"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"total", "uav_uav", "uav_target", "uav_obstacle", "target_obstacle"})
    EXPECT_TRUE(j["collisions"].contains(k)) << k;
  for (const char* k : {"uav_uav", "uav_target", "uav_obstacle"}) EXPECT_TRUE(j["min_clearance"].contains(k)) << k;
  for (const char* k : {"path_length", "smoothness", "switches", "stale_commands", "saturated_commands"}) {
    ASSERT_TRUE(j["per_uav"].contains(k)) << k;
    EXPECT_EQ(j["per_uav"][k].size(), 12u) << k;
  }
  for (const char* k : {"rate", "ticks_checked", "ticks_agreed"}) EXPECT_TRUE(j["claim_agreement"].contains(k)) << k;
  EXPECT_EQ(j["scenario"], "unit");
  EXPECT_EQ(j["method"], "hungarian");
  EXPECT_EQ(j["clock"], "lockstep");
  EXPECT_EQ(j["ticks"], 5);
  EXPECT_EQ(j["capture_time"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["wall_time_s"].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(j["compute_per_tick"]["p99"].get<double>(), 0.3);
  EXPECT_EQ(j["note"], "not json");
  EXPECT_GT(j["path_length_mean"].get<double>(), 0.0);
}

TEST(Outputs, WriteOutputsWritesTheFilesAndAWellFormedFigure) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("roundup-test-world-" + std::to_string(::getpid())) / "run";
  fs::remove_all(dir.parent_path());
  Params p;
  p.name = "unit <&> figure";
  p.time.t_max = 10.0;
  World w(p);
  while (!w.finished()) {
    for (const Body& b : w.bodies())
      if (b.role == Role::Mission) w.record_claim(claim(b.id, w.tick(), 1, 101 + b.id % 3, b.id % 3, b.id / 3));
    w.step(cruise(w));
  }
  w.mark_lost(4, "test");
  w.write_outputs(dir.string());
  for (const char* f : {"summary.json", "trajectories.csv", "events.ndjson", "trajectories.svg", "obstacles.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;

  {
    std::ifstream in(dir / "summary.json");
    const json summary = json::parse(in, nullptr, false);
    EXPECT_FALSE(summary.is_discarded());
  }

  std::ifstream csv(dir / "trajectories.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "tick,time,id,role,x,y,heading,v,assigned_target");
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, w.trajectory().size());

  std::ifstream nd(dir / "events.ndjson");
  std::size_t events = 0;
  while (std::getline(nd, line)) {
    const json e = json::parse(line);
    EXPECT_TRUE(e.contains("tick") && e.contains("time") && e.contains("kind") && e.contains("uav_id"));
    ++events;
  }
  EXPECT_GT(events, 0u);

  std::ifstream svg_in(dir / "trajectories.svg");
  std::stringstream ss;
  ss << svg_in.rdbuf();
  const std::string svg = ss.str();
  std::string why;
  EXPECT_TRUE(well_formed_xml(svg, why)) << why;
  // Two panels: one path per UAV in each, one circle per obstacle in each.
  EXPECT_EQ(count_of(svg, "class=\"path mission\""), 2 * p.uav.count);
  EXPECT_EQ(count_of(svg, "class=\"path target\""), 2 * p.target.count);
  EXPECT_EQ(count_of(svg, "<circle class=\"obstacle static\""), 2 * p.obstacles.static_count);
  EXPECT_EQ(count_of(svg, "<circle class=\"obstacle dynamic\""), 2 * p.obstacles.dynamic_count);
  EXPECT_EQ(count_of(svg, "class=\"track dynamic\""), 2 * p.obstacles.dynamic_count);
  EXPECT_NE(svg.find("(a) roundup process"), std::string::npos);
  EXPECT_NE(svg.find("(b) Bezier-smoothed"), std::string::npos);
  EXPECT_NE(svg.find("unit &lt;&amp;&gt; figure"), std::string::npos);
  EXPECT_LT(svg.size(), 400000u);
  fs::remove_all(dir.parent_path());
}

// The own-position error is shared by every detection of a frame (relative
// sensing): sensed distances to neighbours are accurate to relative_sigma
// although each sensed position is off by about position_sigma.
TEST(Sense, OwnErrorIsSharedByTheFramesDetections) {
  Params p = bare(2, 1);
  p.noise.position_sigma = 3.0;
  p.noise.relative_sigma = 0.0;
  World w(p);
  w.set_pose(1, Vec2(50, 50), 0.0);
  w.set_pose(2, Vec2(70, 50), 0.0);
  w.set_pose(101, Vec2(50, 80), 0.0);
  double abs_err = 0;
  for (int k = 0; k < 20; ++k) {
    const auto frames = w.sense();
    const SensorFrame& f = frames[0];
    ASSERT_EQ(f.uavs.size(), 1u);
    ASSERT_EQ(f.targets.size(), 1u);
    // relative geometry exact ...
    EXPECT_NEAR((f.uavs[0].position - f.position - Vec2(20, 0)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((f.targets[0].position - f.position - Vec2(0, 30)).norm(), 0.0, 1e-9);
    // ... absolute positions not
    abs_err += (f.position - Vec2(50, 50)).norm();
    w.step(hover(w));
  }
  EXPECT_GT(abs_err / 20, 1.0);
}

}  // namespace
}  // namespace roundup::world
