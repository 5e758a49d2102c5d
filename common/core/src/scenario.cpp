// Scenario files. One table of fields (scenario_fields.cpp) drives
// everything: parsing, `--set` overrides, to_yaml, range validation and the
// messages. Cross-field constraints are a second, short table of rules here.
#include "roundup/common/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "scenario_fields.hpp"
#include "scenario_values.hpp"

namespace roundup {
namespace {

using namespace scenario_detail;

// ---- did you mean ----------------------------------------------------------

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string leaf_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

/// The nearest known key, or "" when nothing is close.
std::string suggest(const std::string& unknown) {
  std::vector<std::string> candidates = sections();
  for (const Field& f : fields()) candidates.push_back(f.path);
  const std::string u = lower(unknown);
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const std::string& c : candidates) {
    const size_t d = edit_distance(u, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const size_t limit = std::max<size_t>(1, std::min<size_t>(3, unknown.size() / 3));
  if (best_d <= limit) return best;
  // The right key in the wrong section: `uav.escape` -> `target.escape`.
  const std::string leaf = lower(leaf_of(unknown));
  best.clear();
  best_d = std::numeric_limits<size_t>::max();
  for (const Field& f : fields()) {
    if (leaf_of(f.path) != leaf) continue;
    const size_t d = edit_distance(u, f.path);
    if (d < best_d) {
      best_d = d;
      best = f.path;
    }
  }
  return best;
}

[[noreturn]] void unknown_key(const std::string& source, const std::string& path) {
  std::string msg = source + ": unknown key '" + path + "'";
  const std::string s = suggest(path);
  if (!s.empty()) msg += " (did you mean '" + s + "'?)";
  throw ScenarioError(msg);
}

// ---- applying YAML to Params -----------------------------------------------

std::string shown(const YAML::Node& n, bool quote) {
  if (n.IsScalar()) return quote ? "'" + n.Scalar() + "'" : n.Scalar();
  if (!n.IsDefined() || n.IsNull()) return "''";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// Which source (file or `--set ...`) set each key last, for messages.
class Provenance {
 public:
  explicit Provenance(std::string file) : file_(std::move(file)) {}
  void set(const std::string& path, const std::string& source) { by_path_[path] = {source, ++n_}; }
  /// The source that last set any of `paths` (the file when none was set).
  std::string of(const std::vector<std::string>& paths) const {
    const std::pair<std::string, int>* latest = nullptr;
    for (const std::string& p : paths) {
      const auto it = by_path_.find(p);
      if (it != by_path_.end() && (!latest || it->second.second > latest->second)) {
        latest = &it->second;
      }
    }
    return latest ? latest->first : file_;
  }

 private:
  std::string file_;
  std::map<std::string, std::pair<std::string, int>> by_path_;
  int n_ = 0;
};

class Applier {
 public:
  Applier(Params& p, Provenance& prov) : p_(p), prov_(prov) {}

  /// `path: value` from `source`; `seen` catches duplicate keys in one file.
  void apply(const std::string& path, const YAML::Node& value, const std::string& source, std::set<std::string>* seen) {
    if (const Field* f = find_field(path)) {
      if (seen && !seen->insert(path).second) {
        throw ScenarioError(source + ": duplicate key '" + path + "'");
      }
      try {
        f->read(p_, value, f->range);
      } catch (const BadValue& e) {
        throw ScenarioError(source + ": " + path + " = " + shown(value, e.quote) + ": " + e.what);
      }
      prov_.set(path, source);
      return;
    }
    if (is_section(path)) {
      if (value.IsNull()) return;  // `uav:` with nothing under it
      if (!value.IsMap()) {
        throw ScenarioError(source + ": " + path + " = " + shown(value, true) + ": expected a section (keys under '" +
                            path + ":')");
      }
      for (const auto& kv : value) apply_map_entry(path + ".", kv.first, kv.second, source, seen);
      return;
    }
    unknown_key(source, path);
  }

  void apply_root(const YAML::Node& root, const std::string& source) {
    if (root.IsNull()) return;  // empty file: every default
    if (!root.IsMap()) {
      throw ScenarioError(source + ": expected keys and sections (a YAML mapping) at the top level");
    }
    std::set<std::string> seen;
    for (const auto& kv : root) apply_map_entry("", kv.first, kv.second, source, &seen);
  }

 private:
  void apply_map_entry(const std::string& prefix, const YAML::Node& key, const YAML::Node& value,
                       const std::string& source, std::set<std::string>* seen) {
    if (!key.IsScalar()) {
      throw ScenarioError(source + ": " + (prefix.empty() ? "top level" : prefix) + ": key " + shown(key, true) +
                          " is not a name");
    }
    apply(prefix + key.Scalar(), value, source, seen);
  }

  Params& p_;
  Provenance& prov_;
};

std::string syntax_error(const std::string& source, const YAML::ParserException& e) {
  return source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
         ": YAML syntax error: " + e.msg;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

void apply_override(Applier& applier, const std::string& text) {
  const std::string source = "--set " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw ScenarioError(source + ": expected key=value");
  const std::string path = trim(text.substr(0, eq));
  if (path.empty()) throw ScenarioError(source + ": expected key=value");
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ": YAML syntax error in the value at column " + std::to_string(e.mark.column + 1) +
                        ": " + e.msg);
  }
  applier.apply(path, value, source, nullptr);
}

// ---- validation ------------------------------------------------------------

double number_at(const Params& p, const std::string& path) { return find_field(path)->number(p).value_or(0.0); }

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 100) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-';
  });
}

/// A cross-field rule: the keys it involves (for the source) and a check
/// returning "" or the message after "source: ".
struct Rule {
  std::vector<std::string> keys;
  std::function<std::string(const Params&)> check;
};

std::vector<Rule> make_rules() {
  for (const Order& o : orders()) {
    if (!find_field(o.lhs) || !find_field(o.rhs)) {
      throw std::logic_error(std::string("scenario: order rule on an unknown key: ") + o.lhs);
    }
  }
  std::vector<Rule> rules;
  rules.push_back({{"name"}, [](const Params& p) -> std::string {
                     if (valid_name(p.name)) return "";
                     return "name = " + Codec<std::string>::write(p.name) + ": must be " + find_field("name")->allowed;
                   }});
  for (const Order& o : orders()) {
    rules.push_back({{o.lhs, o.rhs}, [o](const Params& p) -> std::string {
                       const double a = number_at(p, o.lhs);
                       const double b = number_at(p, o.rhs);
                       const bool ok = std::string(o.op) == "<" ? a < b : a <= b;
                       if (ok) return "";
                       return std::string(o.lhs) + " = " + format_double(a) + ": must be " + o.op + " " + o.rhs + " (" +
                              format_double(b) + ")";
                     }});
  }
  rules.push_back({{"target.groups", "target.count", "target.escape"}, [](const Params& p) -> std::string {
                     const TargetParams& t = p.target;
                     if (t.escape != EscapeMode::Group) return "";
                     if (t.count < 2) {
                       return "target.escape = group: needs target.count >= 2 (is " + std::to_string(t.count) + ")";
                     }
                     if (t.groups.empty()) return "";  // {count-1, 1}
                     const std::string g = "target.groups = " + Codec<std::vector<int>>::write(t.groups);
                     if (t.groups.size() < 2) return g + ": group escape needs at least 2 sub-groups";
                     long sum = 0;
                     for (int s : t.groups) {
                       if (s < 1) return g + ": every sub-group size must be >= 1";
                       sum += s;
                     }
                     if (sum != t.count) {
                       return g + ": sizes sum to " + std::to_string(sum) + ", must sum to target.count (" +
                              std::to_string(t.count) + ")";
                     }
                     return "";
                   }});
  // The coverage map has a cell per search_cell x search_cell of the arena,
  // and each searcher scans it every tick: bounded, so that a tiny cell
  // (or a huge arena) is an error, not a run that exhausts memory or time.
  rules.push_back({{"allocation.search_cell", "arena.width", "arena.height"}, [](const Params& p) -> std::string {
                     const double c = p.allocation.search_cell;
                     if (c <= 0) return "";
                     const double cells = std::ceil(p.arena.width / c) * std::ceil(p.arena.height / c);
                     if (cells <= kMaxSearchCells) return "";
                     std::ostringstream m;
                     m << "allocation.search_cell = " << format_double(c) << ": gives " << std::llround(cells)
                       << " cells over the " << format_double(p.arena.width) << " x " << format_double(p.arena.height)
                       << " m arena, at most " << static_cast<long>(kMaxSearchCells) << " (use a larger cell)";
                     return m.str();
                   }});
  // A rough feasibility check: every body with its clearance must fit, with
  // room to spare, in the start square.
  rules.push_back(
      {{"uav.count", "target.count", "obstacles.static_count", "obstacles.dynamic_count", "start.clearance",
        "start.min", "start.max", "uav.radius", "target.radius", "obstacles.static_radius", "obstacles.dynamic_radius"},
       [](const Params& p) -> std::string {
         const double c = p.start.clearance;
         const auto disc = [c](double r) { return kPi * (c + r) * (c + r); };
         const double need = p.uav.count * disc(p.uav.radius) + p.target.count * disc(p.target.radius) +
                             p.obstacles.static_count * disc(p.obstacles.static_radius) +
                             p.obstacles.dynamic_count * disc(p.obstacles.dynamic_radius);
         const double side = p.start.max - p.start.min;
         const double half = 0.5 * side * side;
         if (need <= half) return "";
         std::ostringstream m;
         m << "too crowded to place the starts: " << p.uav.count << " mission UAVs (uav.count) + " << p.target.count
           << " targets (target.count) + " << p.obstacles.static_count << " static (obstacles.static_count) + "
           << p.obstacles.dynamic_count << " dynamic obstacles (obstacles.dynamic_count) with start.clearance "
           << format_double(c) << " m need about " << std::lround(need) << " m^2, more than half of the start square ["
           << format_double(p.start.min) << ", " << format_double(p.start.max) << "]^2 (" << std::lround(half)
           << " m^2)";
         return m.str();
       }});
  return rules;
}

const std::vector<Rule>& rules() {
  static const std::vector<Rule> kRules = make_rules();
  return kRules;
}

void validate_with(const Params& p, const Provenance& prov) {
  for (const Field& f : fields()) {
    const std::optional<double> v = f.number(p);
    if (!v || f.range.contains(*v)) continue;
    const std::string what = std::isfinite(*v) ? "must be " + f.range.describe() : "must be a finite number";
    throw ScenarioError(prov.of({f.path}) + ": " + f.path + " = " + f.text(p) + ": " + what);
  }
  for (const Rule& r : rules()) {
    const std::string msg = r.check(p);
    if (!msg.empty()) throw ScenarioError(prov.of(r.keys) + ": " + msg);
  }
}

}  // namespace

Params parse_scenario(const std::string& yaml_text, const std::string& source_name,
                      const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(syntax_error(source_name, e));
  }
  Params p;
  Provenance prov(source_name);
  Applier applier(p, prov);
  try {
    applier.apply_root(root, source_name);
    for (const std::string& o : overrides) apply_override(applier, o);
  } catch (const YAML::Exception& e) {  // not expected: we never call as<>()
    throw ScenarioError(source_name + ": " + e.what());
  }
  validate_with(p, prov);
  return p;
}

Params load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    throw ScenarioError("cannot read scenario file '" + path + "': " + std::strerror(errno));
  }
  std::string text;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, file)) > 0) text.append(buf, n);
  const bool failed = std::ferror(file) != 0;
  const int err = errno;
  std::fclose(file);
  if (failed) {
    throw ScenarioError("cannot read scenario file '" + path + "': " + std::strerror(err));
  }
  return parse_scenario(text, path, overrides);
}

std::string to_yaml(const Params& p) {
  std::ostringstream out;
  out << "# roundup scenario: every parameter (see docs/parameters.md)\n";
  std::string section = "";
  for (const Field& f : fields()) {
    const std::string s = section_of(f.path);
    if (s != section) {
      out << s << ":\n";
      section = s;
    }
    std::string line = (s.empty() ? "" : "  ") + leaf_of(f.path) + ": " + f.text(p);
    line.resize(std::max<size_t>(line.size() + 1, 32), ' ');
    out << line << "# " << (f.unit.empty() ? "" : "[" + f.unit + "] ") << f.allowed << " -- " << f.meaning << "\n";
  }
  return out.str();
}

void validate(const Params& p, const std::string& source_name) { validate_with(p, Provenance(source_name)); }

}  // namespace roundup
