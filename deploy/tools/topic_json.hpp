// Samples of the roundup topics as JSON (nlohmann::json), for roundup-echo
// and the recordings of roundup-record: one object per sample with the IDL
// field names; vectors as {"x":..,"y":..}, sequences as arrays.
#pragma once

#include <nlohmann/json.hpp>

#include "roundup/dds/node.hpp"

namespace roundup::tools {

/// `sample` points to the generated type of topic k (roundup::msg::State
/// for TopicKind::State, ...).
nlohmann::json sample_to_json(dds::TopicKind k, const void* sample);

/// The sample's uav_id on keyed topics (and event's uav_id), -1 otherwise.
int sample_uav_id(dds::TopicKind k, const void* sample);

}  // namespace roundup::tools
