// The World's private state (World::Impl) and the small helpers its source
// files share: world.cpp (state and step), placement.cpp, sensors.cpp,
// referee.cpp, oracle.cpp, claims.cpp and run_record.cpp. Not installed.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "report_util.hpp"
#include "roundup/common/rng.hpp"
#include "roundup/world/report.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world::detail {

// Random streams, all derived from Params::seed (see world.cpp).
constexpr uint64_t kStaticStream = 1;
constexpr uint64_t kDynamicStream = 2;
constexpr uint64_t kStartStream = 3;
constexpr uint64_t kProcessStream = 4;
constexpr uint64_t kSensorStream = 5;
constexpr uint64_t kRedrawStream = 6;

constexpr double kEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// Event details in millimetres / milliseconds are plenty.
inline double r3(double v) { return std::round(v * 1e3) / 1e3; }

inline double surface_gap(const Vec2& a, double ra, const Vec2& b, double rb) { return (a - b).norm() - ra - rb; }

inline std::string body_name(const Body& b) {
  return (b.role == Role::Mission ? "uav " : "target ") + std::to_string(b.id);
}

/// A mission UAV's claim of one tick, as the world keeps it.
struct ClaimRec {
  uint64_t digest = 0;
  uint64_t input = 0;
  int target = -1;
  int cluster = -1;
  int slot = -1;
  int mode = 0;
  double cost = 0;
};

using ClaimsByTick = std::map<int64_t, std::map<int, ClaimRec>>;  ///< tick -> uav -> claim

using Components = std::vector<std::vector<int>>;  ///< of the radio graph, each ascending

/// Agreement per radio component over the complete ticks (tick -> every
/// expected UAV claimed), the changes of the graph, and the ticks until
/// every component agreed within itself again after each (claims.cpp).
ClaimAgreement::PerComponent component_agreement(const ClaimsByTick& claims, const std::map<int64_t, bool>& complete,
                                                 const std::map<int64_t, Components>& radio_groups);

/// Claim agreement over the whole run (claims.cpp): the mission UAVs
/// expected at tick t are those not lost before it.
ClaimAgreement claim_agreement(const ClaimsByTick& claims, int64_t claims_received, const std::vector<Body>& bodies,
                               const std::map<int, int64_t>& lost_tick, const std::map<int64_t, uint64_t>& truth_groups,
                               const std::map<int64_t, int>& truth_mode, int period_ticks,
                               const std::map<int64_t, Components>& radio_groups = {});

}  // namespace roundup::world::detail

namespace roundup::world {

struct World::Impl {
  explicit Impl(const Params& p) : process(p.seed, detail::kProcessStream), redraw(p.seed, detail::kRedrawStream) {}

  struct TargetRef {
    int64_t enclosed_since = -1;  ///< first tick of the current enclosure
    bool captured = false;
    int64_t captured_tick = -1;  ///< tick of the current capture
    int64_t first_capture_tick = -1;
  };
  using ClaimRec = detail::ClaimRec;

  Rng process;
  Rng redraw;
  int64_t redraw_ticks = 0;
  std::map<int, std::size_t> index;  ///< body id -> index in bodies_
  std::map<int, UavStats> stats;     ///< body id -> counters
  std::map<int, Command> held;       ///< last command received per body
  std::map<int, int> last_target;    ///< last non-negative claimed target per mission UAV
  std::map<int, int64_t> last_claim_tick;
  std::map<int, int64_t> lost_tick;
  std::map<int, TargetRef> targets;
  std::set<std::pair<int, int>> contacts;  ///< (body, body) or (body, -obstacle id)
  CollisionCounts collisions;
  double min_uav_uav = detail::kInf;
  double min_uav_target = detail::kInf;
  double min_uav_obstacle = detail::kInf;
  std::optional<int64_t> roundup_tick;
  std::string reason;
  std::string failure_detail;
  std::vector<int> lost_ids;
  std::vector<int> removed_ids;
  detail::ClaimsByTick claims;
  int64_t claims_received = 0;
  std::map<int, uint64_t> auction_bids;  ///< per UAV, its latest count
  // Ground truth per tick, for the oracle and the re-agreement metric.
  std::map<int64_t, uint64_t> truth_groups;  ///< tick -> digest of the true clusters
  std::map<int64_t, int> truth_mode;         ///< tick -> true escape mode
  /// tick -> components of the true radio graph (uav.comm_range > 0 only)
  std::map<int64_t, std::vector<std::vector<int>>> radio_groups;
  std::map<int, int> oracle_previous;  ///< uav -> target of its previous scored claim
  OracleRecord oracle;
  std::vector<CaptureMark> captures;
  std::map<int, std::vector<Vec2>> obstacle_tracks;
};

}  // namespace roundup::world
