#include "observer.hpp"

namespace roundup::launch {

RunObserver::RunObserver(int domain, bool faults) {
  dds::NodeOptions no;
  no.domain = domain;
  no.name = dds::participant_name("launch");
  node_ = std::make_unique<dds::Node>(no);
  status_r_ = node_->reader(dds::TopicKind::Status);
  if (faults) {
    clock_r_ = node_->reader(dds::TopicKind::Clock);
    claim_r_ = node_->reader(dds::TopicKind::Claim);
    node_->set_wakeup(claim_r_, false);
  }
}

}  // namespace roundup::launch
