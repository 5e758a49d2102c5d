// The values of a scenario file: the allowed ranges of numeric keys and one
// codec per C++ type (read a YAML node, write it back, its number for the
// range check). Private to scenario.cpp and scenario_fields.cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "roundup/common/params.hpp"

namespace roundup::scenario_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

/// Shortest text that reads back to exactly the same double.
inline std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// ---- allowed ranges --------------------------------------------------------

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    const bool above = lo_open ? v > lo : v >= lo;
    const bool below = hi_open ? v < hi : v <= hi;
    return above && below;
  }
  /// "> 0", ">= 1", "in (0, 1]", "any finite number"
  std::string describe() const {
    if (lo == -kInf && hi == kInf) return "any finite number";
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + format_double(lo);
    if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + format_double(hi);
    return std::string("in ") + (lo_open ? "(" : "[") + format_double(lo) + ", " + format_double(hi) +
           (hi_open ? ")" : "]");
  }
};

constexpr double kMaxSearchCells = 10000;  // coverage map cells (allocation.search_cell)

inline Range any_number() { return {}; }
inline Range positive() { return {0.0, kInf, true, false}; }
inline Range non_negative() { return {0.0, kInf, false, false}; }
inline Range at_least(double lo) { return {lo, kInf, false, false}; }
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

// ---- reading one YAML value ------------------------------------------------

/// Thrown by the codecs; the caller adds "source: path = value: ".
struct BadValue {
  std::string what;
  bool quote = true;  ///< quote the offending text (type errors) or not (numbers)
};

/// A plain (unquoted) scalar: `count: "9"` is a string, not an integer.
inline const std::string& plain_scalar(const YAML::Node& n, const char* expected) {
  if (!n.IsScalar() || n.Tag() == "!") throw BadValue{expected};
  return n.Scalar();
}

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// std::from_chars wants no leading '+'.
inline std::string_view strip_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

enum class IntParse { Ok, NotInteger, OutOfRange };

template <class I>
IntParse parse_integer(std::string_view s, I& out) {
  s = strip_plus(s);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc::result_out_of_range) return IntParse::OutOfRange;
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return IntParse::NotInteger;
  return IntParse::Ok;
}

template <class T, class = void>
struct Codec;

template <>
struct Codec<int> {
  static int read(const YAML::Node& n, const Range& range) {
    const std::string& s = plain_scalar(n, "expected an integer");
    long long v = 0;
    switch (parse_integer(s, v)) {
      case IntParse::NotInteger:
        throw BadValue{"expected an integer"};
      case IntParse::OutOfRange:
        throw BadValue{"must be " + range.describe(), false};
      case IntParse::Ok:
        break;
    }
    if (v < INT_MIN || v > INT_MAX) throw BadValue{"must be " + range.describe(), false};
    return static_cast<int>(v);
  }
  static std::string write(int v) { return std::to_string(v); }
  static std::optional<double> number(int v) { return v; }
  static std::string allowed(const Range& r) { return "integer " + r.describe(); }
};

template <>
struct Codec<uint64_t> {
  static uint64_t read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected an integer");
    if (!s.empty() && s[0] == '-') {
      long long neg = 0;
      if (parse_integer(s, neg) == IntParse::NotInteger) throw BadValue{"expected an integer"};
      throw BadValue{"must be >= 0", false};
    }
    uint64_t v = 0;
    switch (parse_integer(s, v)) {
      case IntParse::NotInteger:
        throw BadValue{"expected an integer"};
      case IntParse::OutOfRange:
        throw BadValue{"must be <= " + std::to_string(std::numeric_limits<uint64_t>::max()), false};
      case IntParse::Ok:
        break;
    }
    return v;
  }
  static std::string write(uint64_t v) { return std::to_string(v); }
  static std::optional<double> number(uint64_t) { return std::nullopt; }  // the type is the range
  static std::string allowed(const Range&) {
    return "integer in [0, " + std::to_string(std::numeric_limits<uint64_t>::max()) + "]";
  }
};

template <>
struct Codec<double> {
  static double read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected a number");
    // YAML spells them .nan / .inf / -.inf; from_chars also knows nan, inf.
    std::string word = lower(s);
    if (!word.empty() && (word[0] == '+' || word[0] == '-')) word.erase(0, 1);
    if (!word.empty() && word[0] == '.') word.erase(0, 1);
    if (word == "nan" || word == "inf" || word == "infinity") {
      throw BadValue{"must be a finite number"};
    }
    const std::string_view t = strip_plus(s);
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range) throw BadValue{"must be a finite number"};
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) throw BadValue{"expected a number"};
    if (!std::isfinite(v)) throw BadValue{"must be a finite number"};
    return v;
  }
  static std::string write(double v) { return format_double(v); }
  static std::optional<double> number(double v) { return v; }
  static std::string allowed(const Range& r) { return r.describe(); }
};

template <>
struct Codec<bool> {
  static bool read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected true or false");
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    throw BadValue{"expected true or false"};
  }
  static std::string write(bool v) { return v ? "true" : "false"; }
  static std::optional<double> number(bool) { return std::nullopt; }
  static std::string allowed(const Range&) { return "true | false"; }
};

template <>
struct Codec<std::string> {
  static std::string read(const YAML::Node& n, const Range&) {
    if (!n.IsScalar()) throw BadValue{"expected a string"};
    return n.Scalar();
  }
  static std::string write(const std::string& v) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << v;
    return e.c_str();
  }
  static std::optional<double> number(const std::string&) { return std::nullopt; }
  static std::string allowed(const Range&) { return "string"; }
};

template <>
struct Codec<std::vector<int>> {
  static constexpr const char* kExpected = "expected a list of integers, e.g. [2, 1]";
  static std::vector<int> read(const YAML::Node& n, const Range&) {
    if (!n.IsSequence()) throw BadValue{kExpected};
    std::vector<int> out;
    for (const YAML::Node& item : n) {
      if (!item.IsScalar() || item.Tag() == "!") throw BadValue{kExpected};
      int v = 0;
      if (parse_integer(item.Scalar(), v) != IntParse::Ok) throw BadValue{kExpected};
      out.push_back(v);
    }
    return out;
  }
  static std::string write(const std::vector<int>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  }
  static std::optional<double> number(const std::vector<int>&) { return std::nullopt; }
  static std::string allowed(const Range&) { return "list of integers"; }
};

inline std::vector<ClockMode> enum_values(ClockMode) { return {ClockMode::Lockstep, ClockMode::Realtime}; }
inline std::vector<Method> enum_values(Method) { return {Method::Hungarian, Method::Greedy, Method::Auction}; }
inline std::vector<OnCapture> enum_values(OnCapture) { return {OnCapture::Hold, OnCapture::Land}; }
inline std::vector<EscapeMode> enum_values(EscapeMode) {
  return {EscapeMode::Dispersed, EscapeMode::Formation, EscapeMode::Group};
}

template <class E>
struct Codec<E, std::enable_if_t<std::is_enum_v<E>>> {
  static std::string choices(const char* sep) {
    std::string s;
    for (E v : enum_values(E{})) s += (s.empty() ? "" : sep) + std::string(to_string(v));
    return s;
  }
  static E read(const YAML::Node& n, const Range&) {
    const std::string expected = "expected one of " + choices(", ");
    if (!n.IsScalar()) throw BadValue{expected};
    for (E v : enum_values(E{})) {
      if (n.Scalar() == to_string(v)) return v;
    }
    throw BadValue{expected};
  }
  static std::string write(E v) { return to_string(v); }
  static std::optional<double> number(E) { return std::nullopt; }
  static std::string allowed(const Range&) { return choices(" | "); }
};

}  // namespace roundup::scenario_detail
