// roundup-replay DIR: the samples of a recording (roundup-record) written
// back onto a domain in their recorded order, spaced as they were received
// (scaled by --rate), with the design QoS of each topic (dds::Node), so that
// roundup-echo and any DDS tool see the same traffic again. --render OUT
// draws the run's figure (trajectories.csv, trajectories.svg) again from
// the recorded scenario and ground-truth state, without DDS.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "base64.hpp"
#include "roundup.h"
#include "roundup/common/scenario.hpp"
#include "roundup/dds/node.hpp"
#include "roundup/world/report.hpp"
#include "roundup/world/world.hpp"
#include "tap.hpp"
#include "tools.hpp"

namespace roundup::tools {

namespace fs = std::filesystem;
using nlohmann::json;
using steady = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

namespace {

struct Entry {
  int64_t rx_ns;
  std::size_t order;  // position in its file, keeps equal stamps in order
  dds::TopicKind kind;
  std::vector<uint8_t> cdr;
  json data;
};

json read_meta(const std::string& dir) {
  const fs::path p = fs::path(dir) / "recording.json";
  std::ifstream f(p);
  if (!f) throw std::invalid_argument("'" + dir + "' is not a recording: cannot read " + p.string());
  json meta = json::parse(f, nullptr, false);
  if (meta.is_discarded() || !meta.contains("topics") || !meta["topics"].is_object())
    throw std::invalid_argument(p.string() + " is not a roundup recording (no \"topics\" object)");
  return meta;
}

std::vector<Entry> read_entries(const std::string& dir, const json& meta, const std::vector<std::string>& only,
                                bool keep_data) {
  std::vector<Entry> out;
  for (const auto& [topic, t] : meta["topics"].items()) {
    dds::TopicKind k;
    if (!dds::topic_kind_from_name(topic, k)) {
      spdlog::warn("skipping unknown topic '{}' of the recording", topic);
      continue;
    }
    if (!only.empty() && std::find(only.begin(), only.end(), topic) == only.end()) continue;
    const fs::path p = fs::path(dir) / t.value("file", "");
    std::ifstream f(p);
    if (!f) throw std::invalid_argument("cannot read " + p.string() + " (topic " + topic + ")");
    std::size_t line_no = 0;
    for (std::string line; std::getline(f, line);) {
      ++line_no;
      if (line.empty()) continue;
      json j = json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.contains("rx_ns") || !j.contains("cdr") || !j["cdr"].is_string())
        throw std::invalid_argument(p.string() + ":" + std::to_string(line_no) +
                                    ": not a recorded sample (needs rx_ns and cdr)");
      Entry e{j["rx_ns"].get<int64_t>(), out.size(), k, {}, keep_data ? j["data"] : json()};
      try {
        e.cdr = base64_decode(j["cdr"].get<std::string>());
      } catch (const std::invalid_argument&) {
        throw std::invalid_argument(p.string() + ":" + std::to_string(line_no) + ": cdr is not base64");
      }
      out.push_back(std::move(e));
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) { return a.rx_ns < b.rx_ns; });
  return out;
}

int render(const ReplayOptions& opt, const json& meta) {
  const auto entries = read_entries(opt.dir, meta, {"roundup/scenario", "roundup/state"}, true);
  const json* scen = nullptr;
  for (const auto& e : entries)
    if (e.kind == dds::TopicKind::Scenario) scen = &e.data;
  if (!scen) throw std::invalid_argument("the recording " + opt.dir + " has no roundup/scenario sample to render from");
  world::RunRecord r;
  r.params = parse_scenario(scen->at("params_yaml").get<std::string>(), opt.dir + " (recorded scenario)");
  // Obstacles are not on a topic: the world places them from the scenario and
  // its seed, so its initial state gives them (dynamic ones at their start).
  // The bodies (ids, roles, start poses) likewise; their tracks come from
  // the recorded ground truth below.
  const world::World initial(r.params);
  r.obstacles = initial.obstacles();
  r.bodies = initial.bodies();
  for (const auto& e : entries) {
    if (e.kind != dds::TopicKind::State || !e.data.value("alive", false)) continue;
    const auto& d = e.data;
    world::TrajectoryRow row{d.at("tick").get<int64_t>(),
                             d.at("tick").get<int64_t>() * r.params.time.dt,
                             d.at("uav_id").get<int>(),
                             d.at("role").get<int>() == 1 ? Role::Target : Role::Mission,
                             Vec2(d.at("position").at("x").get<double>(), d.at("position").at("y").get<double>()),
                             d.at("heading").get<double>(),
                             d.at("speed").get<double>(),
                             d.at("assigned_target").get<int>()};
    r.rows.push_back(row);
  }
  if (r.rows.empty()) throw std::invalid_argument("the recording " + opt.dir + " has no roundup/state samples");
  std::stable_sort(r.rows.begin(), r.rows.end(),
                   [](const auto& a, const auto& b) { return a.tick != b.tick ? a.tick < b.tick : a.id < b.id; });
  // Best-effort state may hold a tick twice (never in one run, but a
  // recording of a replay can): keep the first of each (tick, id).
  r.rows.erase(std::unique(r.rows.begin(), r.rows.end(),
                           [](const auto& a, const auto& b) { return a.tick == b.tick && a.id == b.id; }),
               r.rows.end());
  r.ticks = r.rows.back().tick;
  for (auto& b : r.bodies) {  // the final pose of each body, and whether it was still alive
    for (auto it = entries.rbegin(); it != entries.rend(); ++it)
      if (it->kind == dds::TopicKind::State && it->data.at("uav_id").get<int>() == b.id) {
        b.alive = it->data.at("alive").get<bool>();
        b.position = Vec2(it->data.at("position").at("x").get<double>(), it->data.at("position").at("y").get<double>());
        break;
      }
  }
  std::error_code ec;
  fs::create_directories(opt.render, ec);
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"trajectories.csv", world::trajectories_csv(r)},
                                   {"trajectories.svg", world::trajectories_svg(r)}}) {
    std::ofstream f(fs::path(opt.render) / name);
    if (!(f << text)) throw std::runtime_error("cannot write " + (fs::path(opt.render) / name).string());
  }
  std::cout << "rendered " << r.rows.size() << " state rows (" << r.ticks << " ticks) into " << opt.render
            << "/{trajectories.csv,trajectories.svg}\n";
  return kToolOk;
}

}  // namespace

int run_replay(const ReplayOptions& opt, const std::atomic<bool>& stop) {
  const json meta = read_meta(opt.dir);
  if (!opt.render.empty()) return render(opt, meta);
  const auto only = resolve_topics(opt.topics);
  const auto entries = read_entries(opt.dir, meta, only, false);
  if (entries.empty()) {
    std::cerr << "roundup-replay: the recording " << opt.dir << " has no sample to replay\n";
    return kToolIncomplete;
  }
  dds::NodeOptions no;
  no.domain = opt.domain;
  no.name = dds::participant_name("replay");
  dds::Node node(no);
  std::map<dds::TopicKind, std::pair<fdds::DataWriter*, fdds::TypeSupport>> writers;
  for (const auto& e : entries)
    if (!writers.count(e.kind)) writers[e.kind] = {node.writer(e.kind), dds::make_type_support(e.kind)};
  // A recorded sample, deserialized (nullptr if it does not deserialize;
  // the caller deletes it), and the writer it goes out on: sensor frames go
  // into their UAV's partition, as the world writes them.
  const auto deserialized = [](const auto& e, fdds::TypeSupport& ts) -> void* {
    void* sample = ts.create_data();
    if (deserialize(ts, e.cdr, sample)) return sample;
    ts.delete_data(sample);
    return nullptr;
  };
  const auto writer_for = [&](dds::TopicKind k, const void* sample) {
    return dds::partitioned(k) ? node.writer(k, static_cast<const msg::SensorFrame*>(sample)->uav_id())
                               : writers[k].first;
  };
  // The writers of partitioned topics (one per UAV) exist before the
  // delay too, so that readers have matched them by the first sample.
  for (const auto& e : entries) {
    if (!dds::partitioned(e.kind)) continue;
    auto& ts = writers[e.kind].second;
    if (void* sample = deserialized(e, ts)) {
      writer_for(e.kind, sample);
      ts.delete_data(sample);
    }
  }
  spdlog::info("replaying {} samples of {} topics onto domain {} at rate {}", entries.size(), writers.size(),
               opt.domain, opt.rate);
  const auto t_wait = steady::now() + std::chrono::duration<double>(opt.delay);
  while (!stop.load() && steady::now() < t_wait) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto t0 = steady::now();
  const int64_t rx0 = entries.front().rx_ns;
  std::size_t written = 0;
  for (const auto& e : entries) {
    if (stop.load()) break;
    if (opt.rate > 0) {
      const auto due = t0 + std::chrono::nanoseconds(static_cast<int64_t>((e.rx_ns - rx0) / opt.rate));
      while (!stop.load() && steady::now() < due)
        std::this_thread::sleep_for(std::min<steady::duration>(due - steady::now(), std::chrono::milliseconds(50)));
      if (stop.load()) break;
    }
    auto& ts = writers[e.kind].second;
    void* sample = deserialized(e, ts);
    if (!sample) {
      spdlog::warn("a sample of {} does not deserialize; skipped", dds::topic_name(e.kind));
      continue;
    }
    writer_for(e.kind, sample)->write(sample);
    ++written;
    ts.delete_data(sample);
  }
  const double took = std::chrono::duration<double>(steady::now() - t0).count();
  // Let reliable readers fetch the tail before the writers go away.
  for (int i = 0; i < 10 && !stop.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::cout << "replayed " << written << " of " << entries.size() << " samples in " << took << " s onto domain "
            << opt.domain << "\n";
  return written == entries.size() ? kToolOk : kToolIncomplete;
}

}  // namespace roundup::tools
