// roundup-record DIR: every topic of a run into DIR/<topic>.jsonl, one JSON
// object per sample: {"rx_ns": reception time (ns since the epoch, Fast DDS
// SampleInfo), "src_ns": source timestamp, "data": the sample as roundup-echo
// prints it, "cdr": its CDR bytes in base64 (what roundup-replay writes
// back)}, plus DIR/recording.json (domain, topics, types, counts).
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "base64.hpp"
#include "roundup.h"
#include "tap.hpp"
#include "tools.hpp"
#include "topic_json.hpp"

namespace roundup::tools {

namespace fs = std::filesystem;
using nlohmann::json;
using steady = std::chrono::steady_clock;

namespace {

int64_t ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1000000000LL + t.nanosec();
}

std::string short_name(const std::string& topic) { return topic.substr(topic.find('/') + 1); }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return b;
}

}  // namespace

int run_record(const RecordOptions& opt, const std::atomic<bool>& stop) {
  std::vector<std::string> names = resolve_topics(opt.topics);
  if (names.empty())
    for (auto t : dds::all_topics()) names.push_back(dds::topic_name(t));
  std::error_code ec;
  fs::create_directories(opt.dir, ec);
  if (ec) throw std::invalid_argument("cannot create the recording folder '" + opt.dir + "': " + ec.message());

  struct File {
    std::string topic, type, file;
    std::ofstream out;
    uint64_t samples = 0, bytes = 0;
  };
  std::map<std::string, std::unique_ptr<File>> files;
  Tap tap(opt.domain, dds::participant_name("record"));
  for (const auto& n : names) {
    dds::TopicKind k;
    dds::topic_kind_from_name(n, k);
    auto f = std::make_unique<File>();
    f->topic = n;
    f->type = dds::topic_info(k).type_name;
    f->file = short_name(n) + ".jsonl";
    f->out.open(fs::path(opt.dir) / f->file, std::ios::trunc);
    if (!f->out) throw std::invalid_argument("cannot write " + (fs::path(opt.dir) / f->file).string());
    files[n] = std::move(f);
    tap.subscribe(k, 0);  // keep-all: every sample, even while the files lag behind
  }
  const std::string started = utc_now();
  spdlog::info("recording {} topics of domain {} into {}", names.size(), opt.domain, opt.dir);
  const auto t0 = steady::now();
  std::optional<steady::time_point> finished_at;
  std::set<int64_t> clock_ticks;
  const auto elapsed = [&] { return std::chrono::duration<double>(steady::now() - t0).count(); };
  while (!stop.load() && (opt.duration < 0 || elapsed() < opt.duration) &&
         !(finished_at && steady::now() - *finished_at > std::chrono::seconds(1))) {
    tap.poll(0.1, [&](dds::TopicKind k, const void* s, const fdds::SampleInfo& info, fdds::TypeSupport& ts) {
      File& f = *files[dds::topic_name(k)];
      const std::vector<uint8_t> cdr = serialize(ts, s);
      json line{{"rx_ns", ns(info.reception_timestamp)},
                {"src_ns", ns(info.source_timestamp)},
                {"data", sample_to_json(k, s)},
                {"cdr", base64_encode(cdr)}};
      f.out << line.dump() << "\n";
      f.samples++;
      f.bytes += cdr.size();
      if (k == dds::TopicKind::Clock) clock_ticks.insert(static_cast<const msg::Clock*>(s)->tick());
      if (opt.until_finished && !finished_at) {
        const bool clock_end = k == dds::TopicKind::Clock && static_cast<const msg::Clock*>(s)->finished();
        const bool status_end = k == dds::TopicKind::Status && static_cast<const msg::Status*>(s)->mission_state() >= 2;
        if (clock_end || status_end) finished_at = steady::now();
      }
    });
  }
  json meta{{"format", "roundup-recording 1"},
            {"domain", opt.domain},
            {"started_utc", started},
            {"duration_s", elapsed()},
            {"topics", json::object()}};
  // The writers keep the last sample per UAV (docs/design.md "Topics and
  // QoS"): an observer that falls behind a lockstep run at full speed (a
  // loaded CPU) loses samples, the run does not wait for it. The clock has one sample per tick, so its
  // gaps say how much was lost.
  const int64_t missing = clock_ticks.empty() ? 0
                                              : (*clock_ticks.rbegin() - *clock_ticks.begin() + 1) -
                                                    static_cast<int64_t>(clock_ticks.size());
  meta["clock_ticks_missing"] = missing;
  if (missing > 0)
    spdlog::warn(
        "{} clock ticks between the first and the last recorded one are missing: this recorder fell "
        "behind (keep-last writers do not wait for observers); record a realtime run to get them all",
        missing);
  uint64_t total = 0;
  for (auto& [n, f] : files) {
    f->out.close();
    meta["topics"][n] = {{"type", f->type}, {"file", f->file}, {"samples", f->samples}, {"cdr_bytes", f->bytes}};
    total += f->samples;
  }
  std::ofstream(fs::path(opt.dir) / "recording.json") << meta.dump(2) << "\n";
  spdlog::info("recorded {} samples in {:.1f} s into {}", total, elapsed(), opt.dir);
  std::cout << "recorded " << total << " samples in " << fs::path(opt.dir).string() << "\n";
  for (auto& [n, f] : files) std::cout << "  " << n << ": " << f->samples << "\n";
  return total > 0 ? kToolOk : kToolIncomplete;
}

}  // namespace roundup::tools
