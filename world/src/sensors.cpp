// Simulated sensors: each live UAV's frame of the tick (own noisy pose,
// bodies and obstacles within its sensing range). See "World and sensors"
// in docs/design.md.
#include <cmath>
#include <utility>

#include "roundup/common/rng.hpp"
#include "world_impl.hpp"

namespace roundup::world {

namespace {
constexpr double kSenseHeadingSigmaDeg = 1.0;  ///< noise on the sensed own heading
}  // namespace

std::vector<SensorFrame> World::sense() {
  // One generator per tick: the frames of a tick are the same however often
  // they are asked for.
  Rng rng(p_.seed, (static_cast<uint64_t>(tick_) << 8) | detail::kSensorStream);
  const double ps = p_.noise.position_sigma;
  const double vs = p_.noise.velocity_sigma;
  auto noisy = [&](const Vec2& v, double sigma) {
    const double x = v.x() + rng.normal(0.0, sigma);
    const double y = v.y() + rng.normal(0.0, sigma);
    return Vec2(x, y);
  };
  std::vector<SensorFrame> frames;
  for (const Body& b : bodies_) {
    if (!b.alive || b.lost) continue;
    SensorFrame f;
    f.uav_id = b.id;
    f.tick = tick_;
    f.sim_time_ns = sim_time_ns();
    // Sensor model (ours, docs/design.md "World and sensors"): the UAV's own
    // position error e ~ N(0, position_sigma) (GPS) is shared by every
    // detection of the frame, which adds only relative_sigma of its own
    // (onboard relative sensing), so each sensed position is off by about
    // position_sigma in the arena frame, while distances to nearby
    // obstacles and UAVs are accurate to relative_sigma.
    const Vec2 own_error = noisy(Vec2(0, 0), ps);
    f.position = b.position + own_error;
    f.heading = wrap_angle(b.heading + rng.normal(0.0, deg2rad(kSenseHeadingSigmaDeg)));
    f.speed = b.speed;
    const double range = b.role == Role::Mission ? p_.uav.sensing_range : p_.target.sensing_range;
    for (const Body& o : bodies_) {
      if (o.id == b.id || !o.alive) continue;  // lost-but-hovering bodies are still there
      if ((o.position - b.position).norm() > range) continue;
      Detection d;
      d.uav_id = o.id;
      d.position = noisy(o.position + own_error, p_.noise.relative_sigma);
      d.velocity = noisy(o.speed * Vec2(std::cos(o.heading), std::sin(o.heading)), vs);
      (o.role == Role::Target ? f.targets : f.uavs).push_back(d);
    }
    for (const Obstacle& o : obstacles_) {
      if ((o.position - b.position).norm() - o.radius > range) continue;
      ObstacleDetection d;
      d.obstacle_id = o.id;
      d.position = noisy(o.position + own_error, p_.noise.relative_sigma);
      d.velocity = o.dynamic ? noisy(o.velocity, vs) : o.velocity;
      d.radius = o.radius;
      d.dynamic = o.dynamic;
      f.obstacles.push_back(d);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace roundup::world
