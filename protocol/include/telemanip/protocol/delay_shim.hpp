#pragma once
// Sits between encoding and the socket on the sending side: each datagram is held until its
// due time (send time + the model's delay), lost or duplicated as the ChannelModel decides.
// Storage is a fixed pool of slots ordered by a binary heap on (due time, enqueue order), so
// enqueue and release never allocate. release_due() is called from the owner's loop tick
// (1 ms in the stations), so a datagram leaves within one tick of its due time.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <type_traits>
#include <vector>

#include "telemanip/protocol/channel_model.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/datagram_transport.hpp"

namespace telemanip::protocol {

struct ShimCounters {
  std::uint64_t enqueued = 0;
  std::uint64_t lost = 0;        // dropped by the loss model
  std::uint64_t duplicated = 0;  // extra copies made by the dup model
  std::uint64_t overflow = 0;    // dropped because every slot was in use
  std::uint64_t released = 0;
};

inline constexpr std::size_t kDefaultShimCapacity = 8192;
inline constexpr std::size_t kMaxShimCapacity = 262144;  // 75 MB of slots: 20 kHz for 13 s
// Slots a shim needs to hold everything in flight when sending at send_rate_hz through model
// (its largest delay, duplicates included), with a margin; at least the default. Throws
// ConfigError (one line) beyond kMaxShimCapacity.
std::size_t shim_capacity_for(double send_rate_hz, const ChannelModel& model);

class DelayShim {
 public:
  explicit DelayShim(ChannelModel model, std::size_t capacity = kDefaultShimCapacity);

  // Time base: now_ns on the owner's clock; the model sees seconds since the first enqueue.
  // to: where it goes when released (nullptr = the transport's peer).
  void enqueue(std::span<const std::uint8_t> datagram, std::int64_t now_ns, const PeerAddress* to = nullptr);

  // Calls send(bytes, sent_ns, due_ns) - or send(bytes, sent_ns, due_ns, to), to being the
  // PeerAddress* given to enqueue - for every datagram due at now_ns, in due order.
  template <typename Send>
  void release_due(std::int64_t now_ns, Send&& send) {
    while (size_ > 0 && slots_[heap_[0]].due_ns <= now_ns) {
      const std::uint32_t idx = pop_min();
      Slot& s = slots_[idx];
      const std::span<const std::uint8_t> bytes(s.bytes.data(), s.length);
      if constexpr (std::is_invocable_v<Send, std::span<const std::uint8_t>, std::int64_t, std::int64_t,
                                        const PeerAddress*>) {
        send(bytes, s.sent_ns, s.due_ns, s.to.size > 0 ? &s.to : nullptr);
      } else {
        send(bytes, s.sent_ns, s.due_ns);
      }
      free_[free_count_++] = idx;
      ++counters_.released;
    }
  }

  std::size_t in_flight() const { return size_; }
  // Due time of the earliest held datagram, or INT64_MAX when empty.
  std::int64_t next_due_ns() const;
  const ShimCounters& counters() const { return counters_; }
  ChannelModel& model() { return model_; }
  bool passthrough() const {
    const auto& s = model_.spec();
    return s.model == ChannelSpec::Model::kNone && s.loss == 0 && s.dup == 0 && s.outage_every_s == 0;
  }

 private:
  struct Slot {
    std::int64_t due_ns = 0;
    std::int64_t sent_ns = 0;
    std::uint64_t order = 0;
    std::uint16_t length = 0;
    PeerAddress to;  // size 0: the peer
    DatagramBuffer bytes{};
  };
  bool earlier(std::uint32_t a, std::uint32_t b) const {
    const Slot& x = slots_[a];
    const Slot& y = slots_[b];
    return x.due_ns != y.due_ns ? x.due_ns < y.due_ns : x.order < y.order;
  }
  void push(std::uint32_t idx);
  std::uint32_t pop_min();

  ChannelModel model_;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> heap_;
  std::vector<std::uint32_t> free_;
  std::size_t size_ = 0;
  std::size_t free_count_ = 0;
  std::uint64_t order_ = 0;
  bool have_epoch_ = false;
  std::int64_t epoch_ns_ = 0;
  ShimCounters counters_;
};

}  // namespace telemanip::protocol
