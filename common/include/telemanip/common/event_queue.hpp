#pragma once
// A bounded single-producer/single-consumer queue of small typed records, for a 1 kHz loop
// that hands what it did to a helper thread (--record): push() copies a trivially copyable
// record into a preallocated byte ring (no allocation, no lock, no system call) and never
// waits; when the ring has no room the record is counted in dropped() and lost. drain() on the
// consumer's thread hands each record to a callback in push order. Records are variable in
// size (a tactile frame pair is ~600 B, a command ~60 B), so the ring holds bytes; a record
// may wrap around its end and is copied out whole before the callback sees it.
//
// The virtual-time runner, which has no deadline, can ask push() to wait for room instead
// (FullPolicy::kWait): its recording is then complete and deterministic.
#include <atomic>
#include <cstdint>
#include <cstring>
#include <span>
#include <thread>
#include <type_traits>
#include <vector>

namespace telemanip {

class EventQueue {
 public:
  enum class FullPolicy { kDrop, kWait };
  static constexpr std::size_t kMaxRecordBytes = 4096;

  explicit EventQueue(std::size_t capacity_bytes = std::size_t{1} << 21, FullPolicy policy = FullPolicy::kDrop)
      : ring_(round_up_pow2(capacity_bytes)), mask_(ring_.size() - 1), policy_(policy) {}
  EventQueue(const EventQueue&) = delete;
  EventQueue& operator=(const EventQueue&) = delete;

  // Hot-path safe. kind identifies the record's type to the consumer.
  template <typename T>
  bool push(std::uint16_t kind, const T& record) {
    static_assert(std::is_trivially_copyable_v<T>, "records are copied as bytes");
    static_assert(sizeof(T) + sizeof(Header) <= kMaxRecordBytes, "record too large");
    return push_bytes(kind, &record, sizeof(T));
  }

  // Consumer side: f(kind, bytes) for every record pushed so far; returns how many.
  template <typename F>
  std::size_t drain(F&& f) {
    std::size_t n = 0;
    std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    while (tail < head) {
      Header h;
      copy_out(tail, &h, sizeof h);
      copy_out(tail + sizeof h, scratch_, h.size);
      tail += padded(sizeof h + h.size);
      f(h.kind, std::span<const std::uint8_t>(scratch_, h.size));
      tail_.store(tail, std::memory_order_release);
      ++n;
    }
    return n;
  }

  std::uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t waited() const { return waited_.load(std::memory_order_relaxed); }  // kWait pushes that found it full
  std::size_t capacity_bytes() const { return ring_.size(); }
  bool empty() const { return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire); }

  // A record read back as its type (the consumer's side).
  template <typename T>
  static T as(std::span<const std::uint8_t> bytes) {
    T t{};
    std::memcpy(&t, bytes.data(), bytes.size() < sizeof(T) ? bytes.size() : sizeof(T));
    return t;
  }

 private:
  struct Header {
    std::uint32_t size;
    std::uint16_t kind;
    std::uint16_t reserved;
  };
  static constexpr std::size_t padded(std::size_t n) { return (n + 7) & ~std::size_t{7}; }
  static std::size_t round_up_pow2(std::size_t n) {
    std::size_t c = 64;
    while (c < n) c <<= 1;
    return c;
  }

  bool push_bytes(std::uint16_t kind, const void* data, std::size_t size) {
    const std::size_t need = padded(sizeof(Header) + size);
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head + need - tail_.load(std::memory_order_acquire) > ring_.size()) {
      if (policy_ == FullPolicy::kDrop) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
      waited_.fetch_add(1, std::memory_order_relaxed);
      while (head + need - tail_.load(std::memory_order_acquire) > ring_.size()) std::this_thread::yield();
    }
    const Header h{static_cast<std::uint32_t>(size), kind, 0};
    copy_in(head, &h, sizeof h);
    copy_in(head + sizeof h, data, size);
    head_.store(head + need, std::memory_order_release);
    pushed_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  void copy_in(std::uint64_t at, const void* src, std::size_t n) {
    const std::size_t i = at & mask_;
    const std::size_t first = n < ring_.size() - i ? n : ring_.size() - i;
    std::memcpy(ring_.data() + i, src, first);
    std::memcpy(ring_.data(), static_cast<const std::uint8_t*>(src) + first, n - first);
  }
  void copy_out(std::uint64_t at, void* dst, std::size_t n) const {
    const std::size_t i = at & mask_;
    const std::size_t first = n < ring_.size() - i ? n : ring_.size() - i;
    std::memcpy(dst, ring_.data() + i, first);
    std::memcpy(static_cast<std::uint8_t*>(dst) + first, ring_.data(), n - first);
  }

  std::vector<std::uint8_t> ring_;
  std::size_t mask_;
  FullPolicy policy_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // bytes the producer has written
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // bytes the consumer has read
  std::atomic<std::uint64_t> pushed_{0}, dropped_{0}, waited_{0};
  alignas(8) std::uint8_t scratch_[kMaxRecordBytes];  // the consumer's copy of one record
};

}  // namespace telemanip
