// Conversions between the IDL types (generated, roundup::msg) and the plain
// structs of messages.hpp that the cores use.
#pragma once

#include "roundup.h"
#include "roundup/common/messages.hpp"

namespace roundup::dds {

msg::SensorFrame to_msg(const SensorFrame& f);
SensorFrame from_msg(const msg::SensorFrame& m);
msg::Command to_msg(const Command& c);
Command from_msg(const msg::Command& m);
msg::Perception to_msg(const Perception& p);
Perception from_msg(const msg::Perception& m);
msg::Claim to_msg(const Claim& c);
Claim from_msg(const msg::Claim& m);
msg::Bid to_msg(const Bid& b);
Bid from_msg(const msg::Bid& m);
msg::Event to_msg(const Event& e);
Event from_msg(const msg::Event& m);
msg::Status to_msg(const Status& s);
Status from_msg(const msg::Status& m);

}  // namespace roundup::dds
