// The content filter "uav_id = %0" of the per-UAV readers, reading the key
// from the serialized payload. Internal to roundup_dds.
#pragma once

#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace roundup::dds {

namespace fdds = eprosima::fastdds::dds;

/// The name the filter's factory is registered under in every participant.
constexpr const char* kUavIdFilter = "ROUNDUP_UAV_ID";

/// The factory of the filter (one per process).
fdds::IContentFilterFactory& uav_id_filter_factory();

}  // namespace roundup::dds
