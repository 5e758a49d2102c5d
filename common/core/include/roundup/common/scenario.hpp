// Scenario files: YAML with every parameter of params.hpp (defaults when
// absent), `--set key=value` overrides by dotted path, validation that names
// the file, the key and the allowed range.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "roundup/common/params.hpp"

namespace roundup {

/// A scenario that cannot be used. what() is one line a person can act on,
/// e.g. "dispersed.yaml: uav.v_max = -3: must be > 0".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parse YAML text (source_name is used in messages), apply `overrides`
/// ("dotted.key=value", values parsed as YAML scalars), validate.
Params parse_scenario(const std::string& yaml_text, const std::string& source_name,
                      const std::vector<std::string>& overrides = {});

/// Read and parse a file; a missing or unreadable file is a ScenarioError.
Params load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

/// Every parameter as YAML (round-trips through parse_scenario exactly).
std::string to_yaml(const Params& p);

/// Throws ScenarioError if a value is out of range or inconsistent.
void validate(const Params& p, const std::string& source_name);

}  // namespace roundup
