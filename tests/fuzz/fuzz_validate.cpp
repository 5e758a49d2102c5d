// Fuzz targets: the sample validators (common/validate.hpp), one binary per
// validator (FUZZ_command, FUZZ_claim, FUZZ_perception, FUZZ_sensor,
// FUZZ_bid, FUZZ_clock). The input builds a sample with arbitrary numbers (NaN,
// infinities, huge values), ids and sequence lengths; the validator must
// not crash, and what it accepts must hold what the cores rely on: finite
// numbers, ids of the roster with the right role, bounded sequences, ticks
// within the window. A violated property aborts.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "roundup/common/validate.hpp"
#include "roundup_test/samples.hpp"

namespace {

using namespace roundup;

double any_double(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: {
      const uint64_t bits = in.ConsumeIntegral<uint64_t>();
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
    case 1:
      return in.ConsumeFloatingPointInRange<double>(-400.0, 600.0);
    case 2:
      return in.PickValueInArray<double>({std::nan(""), HUGE_VAL, -HUGE_VAL, 0.0, -0.0, 1e308, -1e308, 5e-324});
    default:
      return in.ConsumeFloatingPoint<double>();
  }
}

int any_id(FuzzedDataProvider& in) {
  return in.ConsumeBool() ? in.PickValueInArray({-1, 0, 1, 2, 3, 9, 10, 100, 101, 103, 104, 999, 65535})
                          : in.ConsumeIntegral<int>();
}

int64_t any_tick(FuzzedDataProvider& in) {
  return in.ConsumeBool() ? in.ConsumeIntegralInRange<int64_t>(-3, 130) : in.ConsumeIntegral<int64_t>();
}

Vec2 any_vec(FuzzedDataProvider& in) {
  const double x = any_double(in);
  return Vec2(x, any_double(in));
}

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "accepted a sample that breaks: %s\n", what);
  std::abort();
}

void require(bool ok, const char* what) {
  if (!ok) violated(what);
}

bool fin(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool in_arena(const Vec2& v, const Edge& e) {
  return v.x() >= -e.margin && v.y() >= -e.margin && v.x() <= e.arena_width + e.margin &&
         v.y() <= e.arena_height + e.margin;
}
bool is(const Edge& e, int id, Role want) {
  Role r;
  return e.role_of(id, r) && r == want;
}
bool in_window(int64_t t, const Edge& e) {
  return t >= 0 && (e.tick < 0 || (t >= e.tick - e.behind && t <= e.tick + e.ahead));
}

Edge make_edge(FuzzedDataProvider& in) {
  // The default run: 9 vs 3, 15 obstacles.
  return roundup::test::default_edge(in.ConsumeIntegralInRange<int64_t>(-1, 120));
}

#if defined(FUZZ_command)
/// One command sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  Command c{any_id(in), any_tick(in), any_double(in), any_double(in)};
  if (validate(c, e) == Reject::Ok) {
    Role r;
    require(e.role_of(c.uav_id, r), "command id in the roster");
    require(std::isfinite(c.v) && std::isfinite(c.omega), "finite command");
    require(c.tick == kHelloTick || c.tick == kStillHereTick || in_window(c.tick, e), "command tick in the window");
  }
}
#elif defined(FUZZ_claim)
/// One claim sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  Claim c;
  c.uav_id = any_id(in);
  c.tick = any_tick(in);
  c.target_id = any_id(in);
  c.cluster = any_id(in);
  c.slot = in.ConsumeBool() ? in.ConsumeIntegralInRange<int>(-2, 12) : in.ConsumeIntegral<int>();
  c.slot_position = any_vec(in);
  c.cost = any_double(in);
  c.escape_mode = in.ConsumeIntegral<uint8_t>();
  const int nc = in.ConsumeIntegralInRange<int>(0, 300);
  for (int j = 0; j < nc && in.remaining_bytes() > 0; ++j)
    c.candidates.push_back(Claim::SlotCost{any_id(in), in.ConsumeIntegralInRange<int>(-2, 300), any_double(in)});
  if (validate(c, e) == Reject::Ok) {
    require(c.candidates.size() <= 256, "bounded candidates");
    for (const auto& k : c.candidates)
      require(std::isfinite(k.cost) && k.slot >= -1 && (k.cluster == -1 || is(e, k.cluster, Role::Target)),
              "candidate slot");
    require(is(e, c.uav_id, Role::Mission), "claim of a mission UAV");
    require(c.target_id == -1 || is(e, c.target_id, Role::Target), "claimed target is a target");
    require(c.cluster == -1 || is(e, c.cluster, Role::Target), "cluster key is a target");
    require(std::isfinite(c.cost) && fin(c.slot_position), "finite claim");
    require(c.slot < 0 || in_arena(c.slot_position, e), "slot in the arena");
    require(c.escape_mode <= 2 && c.slot >= -1, "claim fields in range");
    require(in_window(c.tick, e), "claim tick in the window");
  }
}
#elif defined(FUZZ_perception)
/// One perception sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  Perception p;
  p.uav_id = any_id(in);
  p.tick = any_tick(in);
  p.position = any_vec(in);
  p.heading = any_double(in);
  const int n = in.ConsumeIntegralInRange<int>(0, 300);
  for (int j = 0; j < n && in.remaining_bytes() > 0; ++j)
    p.targets.push_back(TargetObservation{any_id(in), any_tick(in), any_vec(in), any_vec(in)});
  p.claim.target_id = any_id(in);
  p.claim.cluster = any_id(in);
  p.claim.slot = in.ConsumeIntegralInRange<int>(-2, 300);
  p.claim.cost = any_double(in);
  if (validate(p, e) == Reject::Ok) {
    require(is(e, p.uav_id, Role::Mission), "perception of a mission UAV");
    require(fin(p.position) && std::isfinite(p.heading) && in_arena(p.position, e), "finite pose in the arena");
    require(p.targets.size() <= static_cast<std::size_t>(e.target_count), "bounded targets");
    for (const auto& t : p.targets) {
      require(is(e, t.target_id, Role::Target), "observed id is a target");
      require(fin(t.position) && fin(t.velocity) && in_arena(t.position, e), "finite observation");
      require(t.stamp_tick <= p.tick, "observation not from the future");
    }
    require(std::isfinite(p.claim.cost) && p.claim.slot >= -1 && p.claim.slot < 256, "finite claim in short");
    require(p.claim.target_id == -1 || is(e, p.claim.target_id, Role::Target), "claimed target is a target");
    require(p.claim.cluster == -1 || is(e, p.claim.cluster, Role::Target), "cluster key is a target");
    require(in_window(p.tick, e), "perception tick in the window");
  }
}
#elif defined(FUZZ_sensor)
/// One sensor sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  SensorFrame f;
  const int own = in.PickValueInArray({1, 5, 9, 101, 103});
  f.uav_id = in.ConsumeBool() ? own : any_id(in);
  f.tick = any_tick(in);
  f.position = any_vec(in);
  f.heading = any_double(in);
  f.speed = any_double(in);
  const int nt = in.ConsumeIntegralInRange<int>(0, 20), nu = in.ConsumeIntegralInRange<int>(0, 20),
            no = in.ConsumeIntegralInRange<int>(0, 40);
  for (int j = 0; j < nt && in.remaining_bytes() > 0; ++j)
    f.targets.push_back(Detection{any_id(in), any_vec(in), any_vec(in)});
  for (int j = 0; j < nu && in.remaining_bytes() > 0; ++j)
    f.uavs.push_back(Detection{any_id(in), any_vec(in), any_vec(in)});
  for (int j = 0; j < no && in.remaining_bytes() > 0; ++j)
    f.obstacles.push_back(ObstacleDetection{any_id(in), any_vec(in), any_vec(in), any_double(in), in.ConsumeBool()});
  if (validate(f, own, e) == Reject::Ok) {
    require(f.uav_id == own, "the receiver's own frame");
    require(fin(f.position) && std::isfinite(f.heading) && std::isfinite(f.speed), "finite own pose");
    require(f.targets.size() <= 3 && f.uavs.size() <= 9 && f.obstacles.size() <= 15, "bounded detections");
    for (const auto& d : f.targets)
      require(is(e, d.uav_id, Role::Target) && fin(d.position) && fin(d.velocity), "target detection");
    for (const auto& d : f.uavs)
      require(is(e, d.uav_id, Role::Mission) && d.uav_id != own && fin(d.position) && fin(d.velocity), "uav detection");
    for (const auto& o : f.obstacles)
      require(o.obstacle_id >= 1 && o.obstacle_id <= 15 && std::isfinite(o.radius) && o.radius > 0 && fin(o.position),
              "obstacle detection");
    require(in_window(f.tick, e), "frame tick in the window");
  }
}
#elif defined(FUZZ_bid)
/// One bid sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  Bid b;
  b.uav_id = any_id(in);
  b.tick = any_tick(in);
  b.layout = in.ConsumeIntegral<uint64_t>();
  b.round = in.ConsumeIntegral<uint32_t>();
  b.cluster_key = any_id(in);
  b.slot = in.ConsumeBool() ? in.ConsumeIntegralInRange<int>(-2, 12) : in.ConsumeIntegral<int>();
  b.price = any_double(in);
  const int n = in.ConsumeIntegralInRange<int>(0, 300);
  for (int j = 0; j < n && in.remaining_bytes() > 0; ++j)
    b.prices.push_back(SlotPrice{any_id(in), in.ConsumeIntegralInRange<int>(-2, 300), any_double(in)});
  if (validate(b, e) == Reject::Ok) {
    require(is(e, b.uav_id, Role::Mission), "bid of a mission UAV");
    require(std::isfinite(b.price), "finite price");
    require(b.cluster_key == -1 || is(e, b.cluster_key, Role::Target), "bid cluster is a target");
    require(b.slot >= -1 && b.prices.size() <= 256, "bid fields in range");
    for (const auto& sp : b.prices)
      require(std::isfinite(sp.price) && sp.slot >= -1 && (sp.cluster_key == -1 || is(e, sp.cluster_key, Role::Target)),
              "slot price");
    require(in_window(b.tick, e), "bid tick in the window");
  }
}
#elif defined(FUZZ_clock)
/// One clock sample from the input; what the validator accepts holds.
void fuzz_one(FuzzedDataProvider& in, const Edge& e) {
  const int64_t tick = any_tick(in);
  std::vector<int> live;
  const int n = in.ConsumeIntegralInRange<int>(0, 300);
  for (int j = 0; j < n && in.remaining_bytes() > 0; ++j) live.push_back(any_id(in));
  if (in.ConsumeBool()) std::sort(live.begin(), live.end());
  if (validate_clock(tick, live, e) == Reject::Ok) {
    require(tick >= 0 && (e.tick < 0 || tick >= e.tick - e.behind), "clock tick");
    require(live.size() <= e.roster.size(), "bounded live ids");
    for (std::size_t i = 0; i < live.size(); ++i) {
      Role r;
      require(e.role_of(live[i], r), "live id in the roster");
      require(i == 0 || live[i - 1] < live[i], "live ids ascending");
    }
  }
}
#else
#error "define one of FUZZ_command, FUZZ_claim, FUZZ_perception, FUZZ_sensor, FUZZ_bid, FUZZ_clock"
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const Edge e = make_edge(in);
  fuzz_one(in, e);
  return 0;
}
