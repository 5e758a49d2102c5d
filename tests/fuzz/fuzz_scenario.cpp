// Fuzz target: the scenario parser (common/core/src/scenario.cpp). Any input
// must either parse or throw ScenarioError with a message (never crash,
// hang or throw anything else); what parses must round-trip through
// to_yaml and parse again to the same YAML.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "roundup/common/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 20000) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  roundup::Params p;
  try {
    p = roundup::parse_scenario(text, "fuzz.yaml");
  } catch (const roundup::ScenarioError& e) {
    if (std::string(e.what()).empty()) std::abort();  // every error says what is wrong
    return 0;
  }
  const std::string yaml = roundup::to_yaml(p);
  try {
    const roundup::Params again = roundup::parse_scenario(yaml, "round-trip");
    if (roundup::to_yaml(again) != yaml) {
      std::fprintf(stderr, "round trip changed the scenario:\n%s\n", yaml.c_str());
      std::abort();
    }
  } catch (const roundup::ScenarioError& e) {
    std::fprintf(stderr, "a parsed scenario does not parse again: %s\n%s\n", e.what(), yaml.c_str());
    std::abort();
  }
  return 0;
}
