// Method `auction` (see auction.hpp): one Bertsekas auction round per call,
// with max-consensus on the prices. Determinism: a round depends only on the
// problem, the peers' bids (in any order: maxima and lowest-id tie breaks)
// and the bidder's own state.
#include "roundup/allocator/auction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roundup::allocator {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

AuctionBidder::AuctionBidder(int uav_id, const AuctionParams& params)
    : id_(uav_id), params_(params), eps_(params.epsilon) {}

void AuctionBidder::start_layout(const SlotProblem& pr, uint64_t layout) {
  // A new layout (clusters or capacities changed): a new auction, warm
  // started - a slot (cluster key, index) that is still there keeps its
  // price, and its holder keeps it. Sensing noise near R_form flips the
  // layout back and forth; a cold start each time made long price wars.
  const auto ns = static_cast<int>(pr.slots.size());
  std::vector<double> price(static_cast<std::size_t>(ns), 0.0);
  int held = -1;
  for (std::size_t j = 0; j < keys_.size() && j < price_.size(); ++j) {
    const int nj = pr.column(keys_[j].first, keys_[j].second);
    if (nj < 0) continue;
    price[static_cast<std::size_t>(nj)] = price_[j];
    if (static_cast<int>(j) == held_) held = nj;
  }
  has_layout_ = true;
  layout_ = layout;
  price_ = std::move(price);
  held_ = held;
  if (held_ < 0) held_price_ = 0;
  round_ = 0;
  quiet_since_ = 0;
  eps_ = params_.epsilon;
}

void AuctionBidder::merge_peers(const SlotProblem& pr, const std::vector<BidMessage>& peers) {
  // Max-consensus on the prices, and who holds what according to the
  // holders' own last bids: highest price wins, ties the lower id.
  const auto ns = static_cast<int>(pr.slots.size());
  std::vector<double> top(static_cast<std::size_t>(ns), -kInf);
  holder_.assign(static_cast<std::size_t>(ns), -1);
  const auto consider = [&](int uav, int j, double price) {
    auto& t = top[static_cast<std::size_t>(j)];
    auto& h = holder_[static_cast<std::size_t>(j)];
    if (price > t || (price == t && (h < 0 || uav < h))) {
      t = price;
      h = uav;
    }
  };
  for (const BidMessage& b : peers) {
    if (b.uav_id == id_ || b.layout != layout_) continue;
    for (const SlotPrice& sp : b.prices) {
      const int j = pr.column(sp.cluster_key, sp.slot);
      if (j >= 0 && std::isfinite(sp.price))
        price_[static_cast<std::size_t>(j)] = std::max(price_[static_cast<std::size_t>(j)], sp.price);
    }
    if (pr.row(b.uav_id) < 0 || !std::isfinite(b.price)) continue;
    const int j = pr.column(b.cluster_key, b.slot);
    if (j >= 0) {
      price_[static_cast<std::size_t>(j)] = std::max(price_[static_cast<std::size_t>(j)], b.price);
      consider(b.uav_id, j, b.price);
    }
  }
  if (held_ >= 0) consider(id_, held_, held_price_);
}

bool AuctionBidder::bid(const SlotProblem& pr) {
  const auto ns = static_cast<int>(pr.slots.size());
  bool active = false;
  if (held_ >= 0 && holder_[static_cast<std::size_t>(held_)] != id_) {
    held_ = -1;  // outbid
    active = true;
  }
  const int me = pr.row(id_);
  if (me < 0 || ns == 0) return active;
  // Net value of each slot for this UAV: -cost - price (its own row only).
  int j1 = -1;
  double v1 = -kInf, v2 = -kInf;
  for (int j = 0; j < ns; ++j) {
    const double c = pr.cost(me, j);
    if (!std::isfinite(c)) continue;
    const double v = -c - price_[static_cast<std::size_t>(j)];
    if (v > v1) {
      v2 = v1;
      v1 = v;
      j1 = j;
    } else if (v > v2) {
      v2 = v;
    }
  }
  if (held_ >= 0 && j1 >= 0) {
    const double vh = -pr.cost(me, held_) - price_[static_cast<std::size_t>(held_)];
    // costs drifted: another slot is better by more than the release
    // margin (with a rounding tolerance: right after a bid vh is exactly
    // v2 - eps)
    if (vh < v1 - std::max(eps_, params_.release) - 1e-9 * (1.0 + std::abs(v1))) {
      holder_[static_cast<std::size_t>(held_)] = -1;
      held_ = -1;
      active = true;
    }
  }
  if (held_ < 0 && j1 >= 0) {
    const double raise = (std::isfinite(v2) ? v1 - v2 : 0.0) + eps_;
    price_[static_cast<std::size_t>(j1)] += raise;
    held_ = j1;
    held_price_ = price_[static_cast<std::size_t>(j1)];
    holder_[static_cast<std::size_t>(j1)] = id_;
    ++bids_;
    active = true;
  }
  return active;
}

void AuctionBidder::update_settled(const SlotProblem& pr, bool active) {
  // Quiescent: nothing happened here and every pursuer holds a distinct slot.
  int holding = 0;
  for (int h : holder_) holding += h >= 0 ? 1 : 0;
  const int wanted = std::min(static_cast<int>(pr.pursuers.size()), static_cast<int>(pr.slots.size()));
  settled_ = !active && holding == wanted;
  if (settled_) {
    quiet_since_ = round_;
  } else if (round_ - quiet_since_ >= static_cast<uint32_t>(std::max(1, params_.max_rounds))) {
    eps_ *= 2.0;  // bounded rounds: a larger step settles sooner
    quiet_since_ = round_;
  }
}

BidMessage AuctionBidder::message(const SlotProblem& pr, int64_t tick) const {
  BidMessage out;
  out.uav_id = id_;
  out.tick = tick;
  out.layout = layout_;
  out.round = round_;
  if (held_ >= 0) {
    const Slot& s = pr.slots[static_cast<std::size_t>(held_)];
    out.cluster_key = pr.frame.clusters[static_cast<std::size_t>(s.cluster)].key();
    out.slot = s.index;
    out.price = held_price_;
  }
  out.prices.reserve(pr.slots.size());
  for (std::size_t j = 0; j < pr.slots.size(); ++j) {
    const Slot& s = pr.slots[j];
    out.prices.push_back(SlotPrice{pr.frame.clusters[static_cast<std::size_t>(s.cluster)].key(), s.index, price_[j]});
  }
  return out;
}

BidMessage AuctionBidder::round(const SlotProblem& pr, const std::vector<BidMessage>& peers, int64_t tick) {
  const uint64_t layout = pr.layout_digest();
  if (!has_layout_ || layout != layout_ || price_.size() != pr.slots.size()) start_layout(pr, layout);
  ++round_;
  keys_.clear();
  for (const Slot& s : pr.slots)
    keys_.emplace_back(pr.frame.clusters[static_cast<std::size_t>(s.cluster)].key(), s.index);
  merge_peers(pr, peers);
  const bool active = bid(pr);
  update_settled(pr, active);
  return message(pr, tick);
}

Allocation AuctionBidder::allocation(const SlotProblem& pr) const {
  std::vector<int> col(pr.pursuers.size(), -1);
  if (has_layout_ && layout_ == pr.layout_digest() && holder_.size() == pr.slots.size()) {
    for (std::size_t j = 0; j < holder_.size(); ++j) {
      const int i = holder_[j] >= 0 ? pr.row(holder_[j]) : -1;
      if (i >= 0 && col[static_cast<std::size_t>(i)] < 0) col[static_cast<std::size_t>(i)] = static_cast<int>(j);
    }
    const int me = pr.row(id_);
    if (me >= 0) col[static_cast<std::size_t>(me)] = held_;
  }
  return make_allocation(pr, col);
}

AuctionRun run_auction(const SlotProblem& pr, const AuctionParams& params, int round_limit) {
  AuctionRun run;
  std::vector<AuctionBidder> bidders;
  for (const auto& p : pr.pursuers) bidders.emplace_back(p.id, params);
  std::vector<BidMessage> last;
  for (int r = 0; r < round_limit; ++r) {
    std::vector<BidMessage> next;
    for (auto& b : bidders) next.push_back(b.round(pr, last, r));
    run.messages += next.size();
    last = std::move(next);
    run.rounds = r + 1;
    if (std::all_of(bidders.begin(), bidders.end(), [](const AuctionBidder& b) { return b.settled(); })) {
      run.settled = true;
      break;
    }
  }
  for (const auto& b : bidders) run.bids += b.bids_placed();
  // Every bidder's own holding: the allocation as a whole.
  std::vector<int> col(pr.pursuers.size(), -1);
  for (std::size_t i = 0; i < bidders.size(); ++i) {
    const Allocation a = bidders[i].allocation(pr);
    const Assignment* mine = a.find(pr.pursuers[i].id);
    if (mine && mine->cluster >= 0)
      col[i] = pr.column(a.clusters[static_cast<std::size_t>(mine->cluster)].key(), mine->slot);
  }
  run.allocation = make_allocation(pr, col);
  return run;
}

}  // namespace roundup::allocator
