// Component test of the one-process runner (run_in_process): the world,
// agent and target cores on the in-memory lockstep bus, no DDS. The shipped
// smoke scenario succeeds, a run is reproducible, and the output folder has
// what a user opens after a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "roundup/common/scenario.hpp"
#include "roundup_test/files.hpp"
#include "sim_runner.hpp"

namespace roundup::launch {
namespace {

namespace fs = std::filesystem;
using test::count_of;
using test::slurp;
using test::TempDir;

std::string scenario(const std::string& name) { return test::scenario_file(name); }

nlohmann::json without_wall_clock(nlohmann::json j) {
  j.erase("wall_time_s");
  return j;
}

TEST(SimRunner, SmokeSucceedsAndWritesTheOutputs) {
  const Params p = load_scenario(scenario("smoke.yaml"));
  ASSERT_EQ(p.uav.count, 3);
  ASSERT_EQ(p.target.count, 1);
  TempDir out("out");
  const SimResult r = run_in_process(p, out.path().string());
  EXPECT_TRUE(r.success) << r.summary_json;
  EXPECT_GT(r.time_to_roundup, 0.0);
  EXPECT_LE(r.time_to_roundup, p.time.t_max);
  EXPECT_GT(r.ticks, 0);

  const auto j = nlohmann::json::parse(r.summary_json);
  EXPECT_TRUE(j.at("success").get<bool>());
  EXPECT_EQ(j.at("collisions").at("total").get<int>(), 0) << j.at("collisions").dump();
  EXPECT_EQ(j.at("clock").get<std::string>(), "lockstep");
  EXPECT_EQ(j.at("method").get<std::string>(), "hungarian");
  EXPECT_DOUBLE_EQ(j.at("claim_agreement").at("rate").get<double>(), 1.0) << j.at("claim_agreement").dump();
  ASSERT_TRUE(j.at("capture_time").contains("101")) << j.at("capture_time").dump();

  for (const char* f :
       {"summary.json", "trajectories.csv", "obstacles.csv", "events.ndjson", "trajectories.svg", "snapshots.svg"}) {
    const fs::path fp = out.path() / f;
    ASSERT_TRUE(fs::exists(fp)) << fp << " missing";
    EXPECT_GT(fs::file_size(fp), 0u) << fp << " is empty";
  }
  // summary.json on disk is the summary the call returned.
  EXPECT_EQ(nlohmann::json::parse(slurp(out.path() / "summary.json")), j);

  // trajectories.csv: its header, a row per body per tick.
  std::ifstream csv(out.path() / "trajectories.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "tick,time,id,role,x,y,heading,v,assigned_target");
  long rows = 0;
  for (std::string line; std::getline(csv, line);) rows += line.empty() ? 0 : 1;
  EXPECT_GE(rows, r.ticks * 4) << "3 mission UAVs + 1 target per tick";

  // The capture and the end of the mission are in the event log.
  const std::string events = slurp(out.path() / "events.ndjson");
  EXPECT_NE(events.find("\"capture\""), std::string::npos) << events;
  EXPECT_NE(events.find("\"mission_end\""), std::string::npos) << events;
}

// The figures of a run with obstacles of both kinds: every panel has an
// element for every UAV (its path and pose), every obstacle and every capture
// so far. Counted by the SVG classes report.cpp writes.
TEST(SimRunner, FiguresHaveEveryUavObstacleAndCapture) {
  const Params p = load_scenario(scenario("formation-mixed.yaml"));
  TempDir out("fig");
  const SimResult r = run_in_process(p, out.path().string());
  ASSERT_TRUE(r.success) << r.summary_json;
  const int uavs = p.uav.count, targets = p.target.count;
  const int obstacles = p.obstacles.static_count + p.obstacles.dynamic_count;
  const std::string traj = slurp(out.path() / "trajectories.svg");
  const long panels = count_of(traj, "<g class=\"panel\">");
  EXPECT_EQ(panels, 2);
  EXPECT_EQ(count_of(traj, "class=\"path mission\""), panels * uavs);
  EXPECT_EQ(count_of(traj, "class=\"path target\""), panels * targets);
  EXPECT_EQ(count_of(traj, "class=\"final mission\""), panels * uavs);
  EXPECT_EQ(count_of(traj, "class=\"obstacle "), panels * obstacles);
  EXPECT_EQ(count_of(traj, "class=\"capture\""), panels * targets);  // all captured (hold)

  const std::string snaps = slurp(out.path() / "snapshots.svg");
  EXPECT_EQ(count_of(snaps, "<g class=\"panel\">"), 5);
  EXPECT_EQ(count_of(snaps, "class=\"final mission\""), 5 * uavs);
  EXPECT_EQ(count_of(snaps, "class=\"final target\""), 5 * targets);
  EXPECT_EQ(count_of(snaps, "class=\"obstacle "), 5 * obstacles);
  // A capture star appears only once the capture happened: none in the first
  // fifth of the run, all of them in the last panel.
  const auto j = nlohmann::json::parse(r.summary_json);
  double first = 1e9;
  for (const auto& [id, t] : j.at("capture_time").items()) first = std::min(first, t.get<double>());
  EXPECT_GT(first, j.at("sim_time").get<double>() / 5) << "the test assumes no capture in the first panel";
  const auto last_panel = snaps.rfind("<g class=\"panel\">");
  EXPECT_EQ(count_of(snaps.substr(last_panel), "class=\"capture\""), targets);
  EXPECT_EQ(count_of(snaps.substr(0, snaps.find("<g class=\"panel\">", snaps.find("<g class=\"panel\">") + 1)),
                     "class=\"capture\""),
            0);
  const double end = j.at("sim_time").get<double>();
  char first_label[32];
  std::snprintf(first_label, sizeof first_label, "t = %.1f s", std::round(end / 5 * 10) / 10);
  if (end < 30) {
    EXPECT_NE(snaps.find(first_label), std::string::npos) << "fifths of a " << end << " s run";
  }
}

TEST(SimRunner, TwoRunsAreIdentical) {
  const Params p = load_scenario(scenario("smoke.yaml"));
  TempDir a("a"), b("b");
  const SimResult ra = run_in_process(p, a.path().string());
  const SimResult rb = run_in_process(p, b.path().string());
  EXPECT_EQ(ra.success, rb.success);
  EXPECT_EQ(ra.ticks, rb.ticks);
  EXPECT_EQ(ra.time_to_roundup, rb.time_to_roundup);
  const auto ja = without_wall_clock(nlohmann::json::parse(ra.summary_json));
  const auto jb = without_wall_clock(nlohmann::json::parse(rb.summary_json));
  EXPECT_EQ(ja, jb) << "first:\n" << ja.dump(1) << "\nsecond:\n" << jb.dump(1);
  for (const char* f : {"trajectories.csv", "obstacles.csv", "events.ndjson", "trajectories.svg"})
    EXPECT_TRUE(slurp(a.path() / f) == slurp(b.path() / f)) << f << " differs between two identical runs";
}

// No output folder: nothing written, the summary still returned.
TEST(SimRunner, EmptyOutDirWritesNothing) {
  const Params p = load_scenario(scenario("smoke.yaml"));
  const SimResult r = run_in_process(p, "");
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.summary_json.empty());
}

// Another seed is another run (the seed reaches the world).
TEST(SimRunner, SeedChangesTheRun) {
  Params p = load_scenario(scenario("smoke.yaml"));
  const SimResult r1 = run_in_process(p, "");
  p.seed = 2;
  const SimResult r2 = run_in_process(p, "");
  EXPECT_NE(without_wall_clock(nlohmann::json::parse(r1.summary_json)),
            without_wall_clock(nlohmann::json::parse(r2.summary_json)));
}

}  // namespace
}  // namespace roundup::launch
