// The Node's picture of its peers: who was discovered, dropped (lease
// expired) or removed, and who owns a participant name (check_source).
#include <algorithm>
#include <sstream>

#include <fastdds/rtps/common/InstanceHandle.h>

#include "roundup/dds/node.hpp"

namespace roundup::dds {

using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

std::vector<PeerEvent> Node::take_peer_events() {
  std::lock_guard<std::mutex> lk(peers_mu_);
  std::vector<PeerEvent> out;
  out.swap(peer_events_);
  return out;
}

std::vector<std::string> Node::peers() const {
  std::lock_guard<std::mutex> lk(peers_mu_);
  std::vector<std::string> out;
  for (const auto& [name, n] : peers_)
    if (n > 0) out.push_back(name);
  return out;
}

void Node::on_participant_discovery(fdds::DomainParticipant*, ParticipantDiscoveryInfo&& info) {
  // Listener callbacks only copy data and notify: they run on a Fast DDS
  // thread.
  PeerEvent ev{PeerEvent::Discovered, info.info.m_participantName.to_string()};
  {
    std::lock_guard<std::mutex> lk(peers_mu_);
    switch (info.status) {
      case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        ev.kind = PeerEvent::Discovered;
        peers_[ev.name]++;
        break;
      case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
        ev.kind = PeerEvent::Removed;
        peers_[ev.name]--;
        break;
      case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        ev.kind = PeerEvent::Dropped;
        peers_[ev.name]--;
        break;
      default:
        return;
    }
    // Who owns a name (check_source): participants in discovery order. A
    // dropped one (lease expired) is kept, marked: it may only have stalled
    // and its data may keep coming; a removed one (clean exit) is forgotten.
    const Prefix prefix = info.info.m_guid.guidPrefix;
    auto& same = by_name_[ev.name];
    if (ev.kind == PeerEvent::Discovered) {
      if (!name_of_.count(prefix)) same.push_back(prefix);
      name_of_[prefix] = ev.name;
      dropped_.erase(prefix);
    } else if (ev.kind == PeerEvent::Dropped) {
      dropped_.insert(prefix);
    } else {
      name_of_.erase(prefix);
      dropped_.erase(prefix);
      same.erase(std::remove(same.begin(), same.end(), prefix), same.end());
    }
    peer_events_.push_back(ev);
  }
  wake();
}

SourceCheck Node::check_source(const fdds::InstanceHandle_t& publication, const std::string& expected) const {
  const Prefix prefix = eprosima::fastrtps::rtps::iHandle2GUID(publication).guidPrefix;
  if (prefix == participant_->guid().guidPrefix) return expected == opt_.name ? SourceCheck::Ok : SourceCheck::Foreign;
  std::lock_guard<std::mutex> lk(peers_mu_);
  const auto it = name_of_.find(prefix);
  if (it == name_of_.end() || it->second != expected) return SourceCheck::Foreign;
  // The owner: the first live participant with the name; if every one was
  // dropped, the newest (a stalled one whose data still comes).
  const auto same = by_name_.find(expected);
  if (same == by_name_.end() || same->second.empty()) return SourceCheck::Foreign;
  const auto live =
      std::find_if(same->second.begin(), same->second.end(), [&](const Prefix& q) { return !dropped_.count(q); });
  const Prefix owner = live != same->second.end() ? *live : same->second.back();
  return owner == prefix ? SourceCheck::Ok : SourceCheck::Duplicate;
}

std::string Node::source_name(const fdds::InstanceHandle_t& publication) const {
  const Prefix prefix = eprosima::fastrtps::rtps::iHandle2GUID(publication).guidPrefix;
  if (prefix == participant_->guid().guidPrefix) return opt_.name;
  std::lock_guard<std::mutex> lk(peers_mu_);
  const auto it = name_of_.find(prefix);
  std::ostringstream s;
  s << (it == name_of_.end() ? std::string("?") : it->second) << " [" << prefix << "]";
  return s.str();
}

}  // namespace roundup::dds
