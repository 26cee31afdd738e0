#include "telemanip/protocol/delay_shim.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"

#include <cstring>
#include <limits>

#include "telemanip/common/clock.hpp"

namespace telemanip::protocol {

DelayShim::DelayShim(ChannelModel model, std::size_t capacity)
    : model_(std::move(model)), slots_(capacity), heap_(capacity), free_(capacity) {
  for (std::size_t i = 0; i < capacity; ++i) free_[i] = static_cast<std::uint32_t>(capacity - 1 - i);
  free_count_ = capacity;
}

void DelayShim::enqueue(std::span<const std::uint8_t> datagram, std::int64_t now_ns, const PeerAddress* to) {
  if (!have_epoch_) {
    epoch_ns_ = now_ns;
    have_epoch_ = true;
  }
  ++counters_.enqueued;
  const ChannelDecision d = model_.decide(ns_to_s(now_ns - epoch_ns_));
  if (d.copies == 0) {
    ++counters_.lost;
    return;
  }
  if (d.copies == 2) ++counters_.duplicated;
  for (int c = 0; c < d.copies; ++c) {
    if (free_count_ == 0 || datagram.size() > kMaxDatagramSize) {
      ++counters_.overflow;
      continue;
    }
    const std::uint32_t idx = free_[--free_count_];
    Slot& s = slots_[idx];
    s.sent_ns = now_ns;
    s.due_ns = now_ns + s_to_ns(d.delay_s[c]);
    s.order = order_++;
    s.length = static_cast<std::uint16_t>(datagram.size());
    s.to = to != nullptr ? *to : PeerAddress{};
    std::memcpy(s.bytes.data(), datagram.data(), datagram.size());
    push(idx);
  }
}

std::int64_t DelayShim::next_due_ns() const {
  return size_ ? slots_[heap_[0]].due_ns : std::numeric_limits<std::int64_t>::max();
}

void DelayShim::push(std::uint32_t idx) {
  std::size_t i = size_++;
  heap_[i] = idx;
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (!earlier(heap_[i], heap_[parent])) break;
    std::swap(heap_[i], heap_[parent]);
    i = parent;
  }
}

std::uint32_t DelayShim::pop_min() {
  const std::uint32_t top = heap_[0];
  heap_[0] = heap_[--size_];
  std::size_t i = 0;
  while (true) {
    const std::size_t l = 2 * i + 1, r = l + 1;
    std::size_t m = i;
    if (l < size_ && earlier(heap_[l], heap_[m])) m = l;
    if (r < size_ && earlier(heap_[r], heap_[m])) m = r;
    if (m == i) break;
    std::swap(heap_[i], heap_[m]);
    i = m;
  }
  return top;
}

std::size_t shim_capacity_for(double send_rate_hz, const ChannelModel& model) {
  const double in_flight = std::ceil(send_rate_hz * model.max_delay_s() * (1.0 + model.spec().dup));
  const double wanted = in_flight + 0.1 * in_flight + 256.0;
  if (!(wanted <= static_cast<double>(kMaxShimCapacity))) {
    throw ConfigError(
        fmt::format("delay spec '{}' at {} datagrams/s holds up to {:.0f} datagrams in flight; the shim "
                    "holds at most {} (lower the rate or the delay)",
                    model.spec().text, send_rate_hz, in_flight, kMaxShimCapacity));
  }
  return std::max(kDefaultShimCapacity, static_cast<std::size_t>(wanted));
}

}  // namespace telemanip::protocol
