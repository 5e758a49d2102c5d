// roundup-echo: --list, TOPIC (JSON lines) and --hz.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "tap.hpp"
#include "tools.hpp"
#include "topic_json.hpp"

namespace roundup::tools {

using nlohmann::json;
using steady = std::chrono::steady_clock;

std::vector<std::string> resolve_topics(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const auto& n : names) {
    dds::TopicKind k;
    if (!dds::topic_kind_from_name(n, k)) {
      std::string known;
      for (auto t : dds::all_topics()) known += std::string(known.empty() ? "" : ", ") + dds::topic_name(t);
      throw std::invalid_argument("unknown topic '" + n + "'; the topics are " + known);
    }
    out.push_back(dds::topic_name(k));
  }
  return out;
}

namespace {

double since(steady::time_point t0) { return std::chrono::duration<double>(steady::now() - t0).count(); }

std::string qos_text(bool reliable, bool transient_local, double deadline_s) {
  std::string s = reliable ? "reliable" : "best-effort";
  s += transient_local ? ", transient-local" : ", volatile";
  if (deadline_s > 0) {
    char b[32];
    std::snprintf(b, sizeof b, ", deadline %.3g s", deadline_s);
    s += b;
  }
  return s;
}

int list(const EchoOptions& opt, const std::atomic<bool>& stop) {
  Tap tap(opt.domain, dds::participant_name("echo"));
  const double duration = opt.duration > 0 ? opt.duration : 2.0;
  const auto t0 = steady::now();
  while (!stop.load() && since(t0) < duration) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto peers = tap.peers();
  const auto eps = tap.endpoints();
  std::map<std::string, const PeerInfo*> by_prefix;
  for (const auto& p : peers) by_prefix[p.guid_prefix] = &p;
  const auto pname = [&](const std::string& prefix) {
    auto it = by_prefix.find(prefix);
    return it == by_prefix.end() ? prefix : it->second->name;
  };
  // topic -> (type, writers, readers)
  struct Topic {
    std::set<std::string> types;
    std::vector<const EndpointInfo*> writers, readers;
  };
  std::map<std::string, Topic> topics;
  for (const auto& e : eps) {
    auto& t = topics[e.topic];
    t.types.insert(e.type);
    (e.writer ? t.writers : t.readers).push_back(&e);
  }
  if (opt.json) {
    json j;
    j["domain"] = opt.domain;
    j["participants"] = json::array();
    for (const auto& p : peers)
      j["participants"].push_back(
          {{"name", p.name}, {"role", p.role}, {"id", p.id}, {"vendor", p.vendor}, {"guid_prefix", p.guid_prefix}});
    j["topics"] = json::array();
    for (const auto& [name, t] : topics) {
      json jt{{"name", name}, {"types", t.types}, {"writers", json::array()}, {"readers", json::array()}};
      for (const auto* kind : {&t.writers, &t.readers})
        for (const auto* e : *kind)
          jt[kind == &t.writers ? "writers" : "readers"].push_back({{"participant", pname(e->participant)},
                                                                    {"reliable", e->reliable},
                                                                    {"transient_local", e->transient_local},
                                                                    {"deadline_s", e->deadline_s}});
      j["topics"].push_back(jt);
    }
    std::cout << j.dump() << std::endl;
    return kToolOk;
  }
  std::printf("domain %d: %zu participants (besides this one), %zu topics\n", opt.domain, peers.size(), topics.size());
  std::printf("participants:\n");
  for (const auto& p : peers)
    std::printf("  %-22s role %-7s id %-4s %s  guid %s\n", p.name.c_str(), p.role.empty() ? "-" : p.role.c_str(),
                p.id >= 0 ? std::to_string(p.id).c_str() : "-", p.vendor.c_str(), p.guid_prefix.c_str());
  std::printf("topics:\n");
  for (const auto& [name, t] : topics) {
    std::string types;
    for (const auto& ty : t.types) types += (types.empty() ? "" : " | ") + ty;
    std::printf("  %-20s type %-26s writers %zu  readers %zu\n", name.c_str(), types.c_str(), t.writers.size(),
                t.readers.size());
    std::set<std::string> wq, rq;
    for (const auto* e : t.writers) wq.insert(qos_text(e->reliable, e->transient_local, e->deadline_s));
    for (const auto* e : t.readers) rq.insert(qos_text(e->reliable, e->transient_local, e->deadline_s));
    for (const auto& q : wq) std::printf("      writer QoS: %s\n", q.c_str());
    for (const auto& q : rq) std::printf("      reader QoS: %s\n", q.c_str());
  }
  return kToolOk;
}

int echo_topic(const EchoOptions& opt, const std::atomic<bool>& stop) {
  const auto name = resolve_topics({opt.topic}).front();
  dds::TopicKind k;
  dds::topic_kind_from_name(name, k);
  Tap tap(opt.domain, dds::participant_name("echo"));
  tap.subscribe(k);
  long n = 0;
  const auto t0 = steady::now();
  while (!stop.load() && (opt.count < 0 || n < opt.count) && (opt.duration < 0 || since(t0) < opt.duration)) {
    tap.poll(0.1, [&](dds::TopicKind kind, const void* s, const fdds::SampleInfo&, fdds::TypeSupport&) {
      if (opt.count >= 0 && n >= opt.count) return;
      if (opt.id >= 0 && sample_uav_id(kind, s) != opt.id) return;
      std::cout << sample_to_json(kind, s).dump() << "\n";
      ++n;
    });
    std::cout.flush();
  }
  return opt.count >= 0 && n < opt.count ? kToolIncomplete : kToolOk;
}

int hz(const EchoOptions& opt, const std::atomic<bool>& stop) {
  std::vector<std::string> names;
  if (opt.topic.empty())
    for (auto t : dds::all_topics()) names.push_back(dds::topic_name(t));
  else
    names = resolve_topics({opt.topic});
  Tap tap(opt.domain, dds::participant_name("echo"));
  for (const auto& n : names) {
    dds::TopicKind k;
    dds::topic_kind_from_name(n, k);
    tap.subscribe(k);
  }
  struct Count {
    uint64_t samples = 0, bytes = 0;
  };
  std::map<std::string, Count> window, total;
  const auto t0 = steady::now();
  auto tw = t0;
  const auto report = [&](const std::map<std::string, Count>& counts, double span, bool final) {
    for (const auto& n : names) {
      auto it = counts.find(n);
      const Count c = it == counts.end() ? Count{} : it->second;
      if (c.samples == 0 && !final) continue;
      const double rate = span > 0 ? c.samples / span : 0, bw = span > 0 ? c.bytes / span : 0;
      if (opt.json) {
        std::cout << json{{"t", since(t0)},   {"topic", n}, {"window_s", span},  {"samples", c.samples},
                          {"bytes", c.bytes}, {"hz", rate}, {"bytes_per_s", bw}, {"final", final}}
                         .dump()
                  << "\n";
      } else {
        std::printf("%s%-20s %9.1f Hz %11.1f KiB/s  (%llu samples, %.0f B each)\n", final ? "total " : "", n.c_str(),
                    rate, bw / 1024.0, static_cast<unsigned long long>(c.samples),
                    c.samples ? static_cast<double>(c.bytes) / c.samples : 0.0);
      }
    }
    std::cout.flush();
  };
  while (!stop.load() && (opt.duration < 0 || since(t0) < opt.duration)) {
    tap.poll(0.05, [&](dds::TopicKind kind, const void* s, const fdds::SampleInfo&, fdds::TypeSupport& ts) {
      if (opt.id >= 0 && sample_uav_id(kind, s) != opt.id) return;
      const uint64_t size = ts->getSerializedSizeProvider(const_cast<void*>(s))();
      auto& w = window[dds::topic_name(kind)];
      auto& t = total[dds::topic_name(kind)];
      w.samples++, t.samples++;
      w.bytes += size, t.bytes += size;
    });
    const double span = std::chrono::duration<double>(steady::now() - tw).count();
    if (span >= opt.window) {
      if (!opt.json) std::printf("--- %.1f s\n", since(t0));
      report(window, span, false);
      window.clear();
      tw = steady::now();
    }
  }
  report(total, since(t0), true);
  return kToolOk;
}

}  // namespace

int run_echo(const EchoOptions& opt, const std::atomic<bool>& stop) {
  if (opt.list) return list(opt, stop);
  if (opt.hz) return hz(opt, stop);
  if (opt.topic.empty()) throw std::invalid_argument("give a TOPIC to echo, or --list, or --hz");
  return echo_topic(opt, stop);
}

}  // namespace roundup::tools
