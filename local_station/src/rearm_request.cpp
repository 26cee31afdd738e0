#include "telemanip/local/rearm_request.hpp"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <string>

namespace telemanip::local {

namespace {
volatile sig_atomic_t g_rearm_signal = 0;
std::atomic<bool> g_rearm_key{false};
void on_sigusr1(int) {
  g_rearm_signal = 1;
}
}  // namespace

void install_rearm_signal() {
  struct sigaction sa {};
  sa.sa_handler = on_sigusr1;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGUSR1, &sa, nullptr);
}

bool take_rearm_signal() {
  const bool signal = g_rearm_signal != 0;
  g_rearm_signal = 0;
  return g_rearm_key.exchange(false) || signal;
}

TerminalRearmKey::TerminalRearmKey() {
  if (!::isatty(STDIN_FILENO)) return;
  thread_ = std::thread([this] {
    std::string line;
    while (!stop_.load()) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char c = 0;
      if (::read(STDIN_FILENO, &c, 1) != 1) return;  // stdin closed
      if (c != '\n') {
        line.push_back(c);
        continue;
      }
      if (line == "r" || line == "rearm") g_rearm_key.store(true);
      line.clear();
    }
  });
}

TerminalRearmKey::~TerminalRearmKey() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace telemanip::local
