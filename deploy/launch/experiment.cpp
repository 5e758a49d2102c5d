#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>

#include "roundup/common/scenario.hpp"
#include "sim_runner.hpp"

namespace roundup::launch {

using nlohmann::json;

namespace {

std::optional<double> num(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string opt(const std::optional<double>& v, int digits = 3) { return v ? fmt(*v, digits) : ""; }

struct Stats {
  long n = 0;
  double sum = 0, sum2 = 0;
  double min = INFINITY;
  void add(const std::optional<double>& v) {
    if (!v || !std::isfinite(*v)) return;
    ++n;
    sum += *v;
    sum2 += *v * *v;
    min = std::min(min, *v);
  }
  double mean() const { return n ? sum / static_cast<double>(n) : NAN; }
  double std() const {
    if (n < 2) return 0.0;
    const double m = mean();
    return std::sqrt(std::max(0.0, (sum2 - static_cast<double>(n) * m * m) / static_cast<double>(n - 1)));
  }
};

std::string cell(const Stats& s, int digits) { return s.n ? fmt(s.mean(), digits) : "–"; }

}  // namespace

RunRow row_from_summary(const std::string& text, const std::string& scenario, const std::string& variant,
                        const std::string& method, uint64_t seed) {
  const json j = json::parse(text);
  RunRow r;
  r.scenario = scenario;
  r.variant = variant;
  r.method = method;
  r.seed = seed;
  r.success = j.value("success", false);
  r.time_to_roundup = num(j, "time_to_roundup");
  if (j.contains("collisions")) {
    const json& c = j["collisions"];
    r.collisions = c.value("uav_uav", 0) + c.value("uav_obstacle", 0) + c.value("uav_target", 0);
  }
  r.switches = j.value("switches_total", 0L);
  r.path_length = num(j, "path_length_mean");
  r.smoothness = num(j, "smoothness_mean");
  if (j.contains("min_clearance")) {
    r.clearance_uav = num(j["min_clearance"], "uav_uav");
    r.clearance_obstacle = num(j["min_clearance"], "uav_obstacle");
  }
  if (j.contains("claim_agreement")) r.agreement = num(j["claim_agreement"], "rate");
  if (j.contains("oracle")) r.oracle_gap = num(j["oracle"], "gap_mean");
  r.wall_s = num(j, "wall_time_s").value_or(0.0);
  if (!r.success) {
    r.failure = j.value("reason", std::string());
    if (j.contains("failure_detail") && j["failure_detail"].is_string() &&
        !j["failure_detail"].get<std::string>().empty())
      r.failure += ": " + j["failure_detail"].get<std::string>();
  }
  return r;
}

Interval wilson(long k, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string csv_header() {
  return "scenario,variant,method,seed,success,time_to_roundup_s,collisions,switches,path_length_m,"
         "smoothness_rad,min_clearance_uav_m,min_clearance_obstacle_m,agreement_rate,oracle_gap,wall_s,"
         "failure";
}

std::string csv_line(const RunRow& r) {
  std::string failure = r.failure;
  std::replace(failure.begin(), failure.end(), '"', '\'');
  std::ostringstream s;
  s << r.scenario << ',' << r.variant << ',' << r.method << ',' << r.seed << ',' << (r.success ? 1 : 0) << ','
    << opt(r.time_to_roundup, 1) << ',' << r.collisions << ',' << r.switches << ',' << opt(r.path_length, 1) << ','
    << opt(r.smoothness, 2) << ',' << opt(r.clearance_uav, 2) << ',' << opt(r.clearance_obstacle, 2) << ','
    << opt(r.agreement, 4) << ',' << opt(r.oracle_gap, 4) << ',' << fmt(r.wall_s, 3) << ",\"" << failure << '"';
  return s.str();
}

std::string markdown_table(const std::vector<RunRow>& rows) {
  struct Group {
    std::string scenario, variant, method;
    long n = 0, ok = 0, collided = 0;
    Stats time, switches, path, smooth, clear_uav, clear_obs, agree, gap;
  };
  std::vector<Group> groups;
  std::map<std::string, std::size_t> index;
  for (const RunRow& r : rows) {
    const std::string key = r.scenario + "\x1f" + r.variant + "\x1f" + r.method;
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, groups.size()).first;
      Group g;
      g.scenario = r.scenario;
      g.variant = r.variant;
      g.method = r.method;
      groups.push_back(std::move(g));
    }
    Group& g = groups[it->second];
    ++g.n;
    g.ok += r.success ? 1 : 0;
    g.collided += r.collisions > 0 ? 1 : 0;
    if (r.success) g.time.add(r.time_to_roundup);
    g.switches.add(static_cast<double>(r.switches));
    g.path.add(r.path_length);
    g.smooth.add(r.smoothness);
    g.clear_uav.add(r.clearance_uav);
    g.clear_obs.add(r.clearance_obstacle);
    g.agree.add(r.agreement);
    g.gap.add(r.oracle_gap);
  }
  const bool variants =
      std::any_of(groups.begin(), groups.end(), [](const Group& g) { return g.variant != "default"; });
  std::ostringstream s;
  s << "| scenario |" << (variants ? " variant |" : "")
    << " method | runs | success | 95 % CI | time to roundup (s) | runs with a collision | switches / run |"
       " path length (m) | smoothness (rad) | min UAV-UAV clearance (m) | min UAV-obstacle clearance (m) |"
       " agreement | oracle gap |\n";
  s << "|---|" << (variants ? "---|" : "") << "---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Group& g : groups) {
    const Interval ci = wilson(g.ok, g.n);
    const std::string time = g.time.n ? fmt(g.time.mean(), 1) + " ± " + fmt(g.time.std(), 1) : "–";
    s << "| " << g.scenario << " |" << (variants ? " " + g.variant + " |" : "") << ' ' << g.method << " | " << g.n
      << " | " << fmt(100.0 * static_cast<double>(g.ok) / static_cast<double>(std::max(1L, g.n)), 1) << " % | "
      << fmt(100 * ci.lo, 1) << "–" << fmt(100 * ci.hi, 1) << " % | " << time << " | " << g.collided << " | "
      << cell(g.switches, 1) << " | " << cell(g.path, 0) << " | " << cell(g.smooth, 1) << " | "
      << (g.clear_uav.n ? fmt(g.clear_uav.min, 2) : "–") << " | " << (g.clear_obs.n ? fmt(g.clear_obs.min, 2) : "–")
      << " | " << cell(g.agree, 3) << " | " << (g.gap.n ? fmt(100 * g.gap.mean(), 2) + " %" : "–") << " |\n";
  }
  return s.str();
}

double sign_test_p(long wins, long losses) {
  const long n = wins + losses;
  if (n <= 0) return 1.0;
  const long k = std::min(wins, losses);
  // 2 * P(X <= k), X ~ Binomial(n, 1/2), summed in log space (n may be
  // thousands).
  const double ln_total = std::lgamma(static_cast<double>(n) + 1) - static_cast<double>(n) * std::log(2.0);
  double sum = 0.0;
  for (long i = 0; i <= k; ++i)
    sum += std::exp(ln_total - std::lgamma(static_cast<double>(i) + 1) - std::lgamma(static_cast<double>(n - i) + 1));
  return std::min(1.0, 2.0 * sum);
}

std::string paired_table(const std::vector<RunRow>& rows) {
  std::vector<std::string> variants;
  for (const RunRow& r : rows)
    if (std::find(variants.begin(), variants.end(), r.variant) == variants.end()) variants.push_back(r.variant);
  if (variants.size() < 2) return "";
  const std::string& base = variants.front();
  // (scenario, method, seed) -> the first variant's run.
  std::map<std::tuple<std::string, std::string, uint64_t>, const RunRow*> first;
  for (const RunRow& r : rows)
    if (r.variant == base) first[{r.scenario, r.method, r.seed}] = &r;
  struct Pair {
    std::string scenario, variant, method;
    long n = 0, won = 0, lost = 0, coll_more = 0, coll_fewer = 0;
  };
  std::vector<Pair> pairs;
  std::map<std::string, std::size_t> index;
  std::map<std::string, Pair> totals;  // variant + method -> over all scenarios
  for (const RunRow& r : rows) {
    if (r.variant == base) continue;
    const auto it = first.find({r.scenario, r.method, r.seed});
    if (it == first.end()) continue;
    const RunRow& b = *it->second;
    const std::string key = r.scenario + "\x1f" + r.variant + "\x1f" + r.method;
    auto at = index.find(key);
    if (at == index.end()) {
      at = index.emplace(key, pairs.size()).first;
      pairs.push_back(Pair{r.scenario, r.variant, r.method});
    }
    Pair& total = totals.try_emplace(r.variant + "\x1f" + r.method, Pair{"all", r.variant, r.method}).first->second;
    for (Pair* p : {&pairs[at->second], &total}) {
      ++p->n;
      p->won += (r.success && !b.success) ? 1 : 0;
      p->lost += (!r.success && b.success) ? 1 : 0;
      p->coll_more += (r.collisions > 0 && b.collisions == 0) ? 1 : 0;
      p->coll_fewer += (r.collisions == 0 && b.collisions > 0) ? 1 : 0;
    }
  }
  for (const std::string& v : variants) {
    if (v == base) continue;
    for (const auto& [key, t] : totals)
      if (t.variant == v) pairs.push_back(t);
  }
  std::ostringstream s;
  s << "| scenario | variant | method | paired runs | only it succeeded | only " << base
    << " succeeded | sign test p | only it collided | only " << base << " collided | sign test p |\n";
  s << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Pair& p : pairs) {
    s << "| " << p.scenario << " | " << p.variant << " | " << p.method << " | " << p.n << " | " << p.won << " | "
      << p.lost << " | " << fmt(sign_test_p(p.won, p.lost), 3) << " | " << p.coll_more << " | " << p.coll_fewer << " | "
      << fmt(sign_test_p(p.coll_more, p.coll_fewer), 3) << " |\n";
  }
  return s.str();
}

std::string success_chart_svg(const std::vector<RunRow>& rows, const std::string& title) {
  std::vector<std::string> cells, methods;
  std::map<std::pair<std::string, std::string>, std::pair<long, long>> ok_n;  // (cell, method) -> (ok, n)
  for (const RunRow& r : rows) {
    const std::string cell = r.variant == "default" ? r.scenario : r.scenario + " / " + r.variant;
    if (std::find(cells.begin(), cells.end(), cell) == cells.end()) cells.push_back(cell);
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
    auto& c = ok_n[{cell, r.method}];
    c.first += r.success ? 1 : 0;
    ++c.second;
  }
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#7f7f7f", "#2ca02c", "#9467bd", "#8c564b"};
  const double bar = 12, inner = 4, outer = 18, left = 60, top = 56, plot_h = 260, bottom = 150;
  const double group_w = static_cast<double>(methods.size()) * (bar + inner) - inner;
  const double width = left + static_cast<double>(cells.size()) * (group_w + outer) + 20;
  const double height = top + plot_h + bottom;
  const auto y = [&](double frac) { return top + plot_h * (1.0 - frac); };
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\""
    << fmt(width, 0) << "\" height=\"" << fmt(height, 0) << "\" viewBox=\"0 0 " << fmt(width, 0) << ' '
    << fmt(height, 0)
    << "\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  o << "<text x=\"" << fmt(width / 2, 1) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" << title
    << "</text>\n";
  for (int pct = 0; pct <= 100; pct += 20) {
    o << "<line x1=\"" << left << "\" x2=\"" << fmt(width - 20, 1) << "\" y1=\"" << fmt(y(pct / 100.0), 1) << "\" y2=\""
      << fmt(y(pct / 100.0), 1) << "\" stroke=\"" << (pct ? "#e5e5e5" : "#000") << "\"/>\n";
    o << "<text x=\"" << left - 6 << "\" y=\"" << fmt(y(pct / 100.0) + 4, 1)
      << "\" text-anchor=\"end\" font-size=\"10\">" << pct << " %</text>\n";
  }
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const double x0 = left + 10 + static_cast<double>(c) * (group_w + outer);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto it = ok_n.find({cells[c], methods[m]});
      if (it == ok_n.end()) continue;
      const auto [ok, n] = it->second;
      const double rate = static_cast<double>(ok) / static_cast<double>(n);
      const Interval ci = wilson(ok, n);
      const double x = x0 + static_cast<double>(m) * (bar + inner);
      o << "<rect class=\"bar\" data-cell=\"" << cells[c] << "\" data-method=\"" << methods[m] << "\" x=\"" << fmt(x, 1)
        << "\" y=\"" << fmt(y(rate), 1) << "\" width=\"" << bar << "\" height=\"" << fmt(plot_h * rate, 1)
        << "\" fill=\"" << colours[m % 6] << "\"><title>" << cells[c] << ", " << methods[m] << ": " << ok << "/" << n
        << "</title></rect>\n";
      o << "<path class=\"ci\" d=\"M" << fmt(x + bar / 2, 1) << ',' << fmt(y(ci.lo), 1) << " V" << fmt(y(ci.hi), 1)
        << " M" << fmt(x + 2, 1) << ',' << fmt(y(ci.hi), 1) << " H" << fmt(x + bar - 2, 1) << " M" << fmt(x + 2, 1)
        << ',' << fmt(y(ci.lo), 1) << " H" << fmt(x + bar - 2, 1)
        << "\" stroke=\"#000\" stroke-width=\"1\" fill=\"none\"/>\n";
    }
    const double cx = x0 + group_w / 2, cy = top + plot_h + 10;
    o << "<text x=\"" << fmt(cx, 1) << "\" y=\"" << fmt(cy, 1)
      << "\" font-size=\"10\" text-anchor=\"end\" transform=\"rotate(-45 " << fmt(cx, 1) << ' ' << fmt(cy, 1) << ")\">"
      << cells[c] << "</text>\n";
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const double x = left + static_cast<double>(m) * 120, yy = height - 18;
    o << "<rect x=\"" << fmt(x, 1) << "\" y=\"" << fmt(yy - 10, 1) << "\" width=\"12\" height=\"12\" fill=\""
      << colours[m % 6] << "\"/><text x=\"" << fmt(x + 18, 1) << "\" y=\"" << fmt(yy, 1) << "\" font-size=\"12\">"
      << methods[m] << "</text>\n";
  }
  o << "<text x=\"" << fmt(left + static_cast<double>(methods.size()) * 120, 1) << "\" y=\"" << fmt(height - 8, 1)
    << "\" font-size=\"11\" fill=\"#444\">whiskers: Wilson 95 % interval</text>\n";
  o << "</svg>\n";
  return o.str();
}

std::vector<RunRow> run_experiment(const ExperimentSpec& spec, const std::function<void(int, int)>& progress) {
  struct Job {
    std::string path, scenario, method;
    const Variant* variant;
    uint64_t seed;
  };
  std::vector<Job> jobs;
  for (const auto& path : spec.scenarios) {
    const std::string name = std::filesystem::path(path).stem().string();
    for (const auto& v : spec.variants)
      for (const auto& m : spec.methods)
        for (int s = 0; s < spec.seeds; ++s)
          jobs.push_back(Job{path, name, m, &v, spec.first_seed + static_cast<uint64_t>(s)});
  }
  // Validate every (scenario, variant, method) once before any run, so a bad
  // file or override fails at once with its message.
  for (const auto& path : spec.scenarios)
    for (const auto& v : spec.variants)
      for (const auto& m : spec.methods) {
        std::vector<std::string> sets = spec.sets;
        sets.insert(sets.end(), v.sets.begin(), v.sets.end());
        sets.push_back("method=" + m);
        (void)load_scenario(path, sets);
      }

  std::vector<RunRow> rows(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex mu;
  std::exception_ptr error;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      const Job& job = jobs[i];
      try {
        std::vector<std::string> sets = spec.sets;
        sets.insert(sets.end(), job.variant->sets.begin(), job.variant->sets.end());
        sets.push_back("method=" + job.method);
        sets.push_back("seed=" + std::to_string(job.seed));
        const Params p = load_scenario(job.path, sets);
        const SimResult r = run_in_process(p, "");
        rows[i] = row_from_summary(r.summary_json, job.scenario, job.variant->name, job.method, job.seed);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        next.store(jobs.size());
        return;
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(mu);
        progress(d, static_cast<int>(jobs.size()));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, spec.jobs); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return rows;
}

}  // namespace roundup::launch
