#pragma once
// The state of one device line as its I/O thread sees it, readable from any thread.
#include <atomic>
#include <cstdint>

namespace telemanip::devices {

enum class LineState { kConnecting = 0, kOk, kFault };

class LineHealth {
 public:
  void set(LineState s, const char* reason) {
    reason_.store(reason, std::memory_order_relaxed);
    state_.store(s, std::memory_order_release);
  }
  LineState state() const { return state_.load(std::memory_order_acquire); }
  const char* reason() const { return reason_.load(std::memory_order_relaxed); }

 private:
  std::atomic<LineState> state_{LineState::kConnecting};
  std::atomic<const char*> reason_{"connecting"};
};

}  // namespace telemanip::devices
