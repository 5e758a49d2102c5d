// roundup-launch's fault specs (deploy/launch/faults.hpp): parsing, checks
// against the scenario, and the reproducible chaos plan.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <stdexcept>

#include "faults.hpp"

namespace roundup::launch {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Faults, Parse) {
  Fault f = parse_fault(Fault::Kill, "agent:3@10");
  EXPECT_EQ(f.role, "agent");
  EXPECT_EQ(f.id, 3);
  EXPECT_DOUBLE_EQ(f.at_s, 10.0);
  f = parse_fault(Fault::Term, "world@2.5");
  EXPECT_EQ(f.role, "world");
  EXPECT_EQ(f.id, -1);
  EXPECT_EQ(process_name(f), "world");
  f = parse_fault(Fault::Restart, "target:101@12");
  EXPECT_EQ(process_name(f), "target 101");
  for (const char* bad : {"agent:3", "agnt:3@1", "agent@1", "agent:x@1", "agent:3@soon", "agent:-2@1", "agent:3@nan"})
    EXPECT_NE(error_of([&] { parse_fault(Fault::Kill, bad); }).find("--kill '"), std::string::npos) << bad;
}

TEST(Faults, CheckedAgainstTheScenario) {
  Params p;  // 9 vs 3, t_max 60
  const auto check = [&](std::vector<Fault> f) { return error_of([&] { check_faults(f, p); }); };
  EXPECT_EQ(check({parse_fault(Fault::Kill, "agent:3@10"), parse_fault(Fault::Restart, "agent:3@12")}), "");
  EXPECT_NE(check({parse_fault(Fault::Kill, "agent:10@1")}).find("mission UAVs 1..9"), std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Kill, "target:104@1")}).find("targets 101..103"), std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Kill, "agent:1@60")}).find("t_max"), std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Restart, "agent:1@5")}).find("not down"), std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Kill, "agent:1@5"), parse_fault(Fault::Term, "agent:1@6")}).find("already down"),
            std::string::npos);
  EXPECT_NE(
      check({parse_fault(Fault::Kill, "world@5"), parse_fault(Fault::Restart, "world@6")}).find("cannot be restarted"),
      std::string::npos);
  // --stop / --cont: a stalled agent or target, continued later.
  EXPECT_EQ(check({parse_fault(Fault::Stop, "agent:3@10"), parse_fault(Fault::Cont, "agent:3@12")}), "");
  EXPECT_EQ(check({parse_fault(Fault::Stop, "target:101@10")}), "");  // never continued: the launcher does at the end
  EXPECT_EQ(check({parse_fault(Fault::Stop, "agent:3@10"), parse_fault(Fault::Kill, "agent:3@12")}), "");
  EXPECT_NE(check({parse_fault(Fault::Cont, "agent:3@12")}).find("not stopped"), std::string::npos);
  EXPECT_NE(
      check({parse_fault(Fault::Stop, "agent:3@10"), parse_fault(Fault::Stop, "agent:3@11")}).find("already stopped"),
      std::string::npos);
  EXPECT_NE(
      check({parse_fault(Fault::Stop, "agent:3@10"), parse_fault(Fault::Term, "agent:3@11")}).find("--cont it first"),
      std::string::npos);
  EXPECT_NE(
      check({parse_fault(Fault::Kill, "agent:3@10"), parse_fault(Fault::Stop, "agent:3@11")}).find("already down"),
      std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Stop, "agent:3@10"), parse_fault(Fault::Restart, "agent:3@11")}).find("not down"),
            std::string::npos);
  EXPECT_NE(check({parse_fault(Fault::Stop, "world@5")}).find("world cannot be stopped"), std::string::npos);
  // Sorted by time.
  const auto sorted =
      check_faults({parse_fault(Fault::Restart, "agent:3@12"), parse_fault(Fault::Kill, "agent:3@10")}, p);
  EXPECT_EQ(sorted.front().kind, Fault::Kill);
}

TEST(Faults, ChaosIsReproducibleAndDistinct) {
  Params p;
  const auto a = chaos_faults(4, 7, p, 5, 12);
  const auto b = chaos_faults(4, 7, p, 5, 12);
  const auto c = chaos_faults(4, 8, p, 5, 12);
  ASSERT_EQ(a.size(), 4u);
  std::set<int> ids;
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_DOUBLE_EQ(a[i].at_s, b[i].at_s);
    EXPECT_GE(a[i].at_s, 5.0 - 1e-9);
    EXPECT_LE(a[i].at_s, 12.0 + 1e-9);
    EXPECT_TRUE(a[i].chaos);
    EXPECT_EQ(a[i].role, "agent");
    ids.insert(a[i].id);
    differs = differs || a[i].id != c[i].id || a[i].at_s != c[i].at_s;
  }
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_TRUE(differs);
  EXPECT_NE(error_of([&] { chaos_faults(10, 1, p); }).find("uav.count = 9"), std::string::npos);
  EXPECT_NE(error_of([&] { chaos_faults(1, 1, p, 30, 10); }).find("--chaos-window"), std::string::npos);
  EXPECT_EQ(chaos_faults(9, 3, p).size(), 9u);  // every mission agent
}

}  // namespace
}  // namespace roundup::launch
