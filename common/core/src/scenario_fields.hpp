// The table of scenario keys (one Field per key, in the order of
// docs/parameters.md) and the ordering rules between numeric keys. Private
// to scenario.cpp, which parses, checks and writes scenario files with it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "roundup/common/params.hpp"
#include "scenario_values.hpp"

namespace roundup::scenario_detail {

struct Field {
  std::string path;  ///< "uav.v_max"
  std::string unit;  ///< "m/s", "" when dimensionless
  std::string meaning;
  Range range;          ///< numeric fields; checked by validate()
  std::string allowed;  ///< human-readable allowed values (range plus cross-field rules)
  std::function<void(Params&, const YAML::Node&, const Range&)> read;  ///< throws BadValue
  std::function<std::string(const Params&)> text;                      ///< YAML text
  std::function<std::optional<double>(const Params&)> number;          ///< for range checks
};

/// lhs op rhs, both numeric fields: "control.r1 < control.r2".
struct Order {
  const char* lhs;
  const char* op;  ///< "<" or "<="
  const char* rhs;
};

/// Every key, built once.
const std::vector<Field>& fields();
/// The field of a dotted path, or nullptr.
const Field* find_field(const std::string& path);
/// "uav" of "uav.v_max"; "" for a top-level key.
std::string section_of(const std::string& path);
/// Section names in table order.
std::vector<std::string> sections();
bool is_section(const std::string& name);
/// lhs op rhs rules between numeric keys.
const std::vector<Order>& orders();

}  // namespace roundup::scenario_detail
