#pragma once
// The operator's deliberate re-arm after a device fault: SIGUSR1, or `r` and Enter on the
// terminal the station runs in (only when stdin is a terminal). Both only raise a flag that a
// helper thread hands to LocalStation::request_rearm(); the console stays read-only.
#include <atomic>
#include <thread>

namespace telemanip::local {

// SIGUSR1 sets a flag (async-signal-safe); take_rearm_signal() reads and clears it.
void install_rearm_signal();
bool take_rearm_signal();

// Reads stdin lines while it lives, if stdin is a terminal; `r` (or `rearm`) raises the flag
// take_rearm_signal() returns.
class TerminalRearmKey {
 public:
  TerminalRearmKey();
  ~TerminalRearmKey();
  TerminalRearmKey(const TerminalRearmKey&) = delete;
  TerminalRearmKey& operator=(const TerminalRearmKey&) = delete;
  bool listening() const { return thread_.joinable(); }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace telemanip::local
