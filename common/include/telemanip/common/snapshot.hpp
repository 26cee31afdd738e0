#pragma once
// Hands a small trivially-copyable value from the loop thread to a monitor thread without a
// lock: a sequence lock over atomic words. publish() never waits; read() retries while a
// publish is in progress.
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace telemanip {

template <typename T>
class Snapshot {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  void publish(const T& value) {
    std::array<std::uint64_t, kWords> tmp{};
    std::memcpy(tmp.data(), &value, sizeof(T));
    const auto s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(tmp[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }

  T read() const {
    std::array<std::uint64_t, kWords> tmp{};
    while (true) {
      const auto s1 = seq_.load(std::memory_order_acquire);
      for (std::size_t i = 0; i < kWords; ++i) tmp[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if ((s1 & 1) == 0 && seq_.load(std::memory_order_relaxed) == s1) break;
    }
    T value;
    std::memcpy(static_cast<void*>(&value), tmp.data(), sizeof(T));
    return value;
  }

 private:
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace telemanip
