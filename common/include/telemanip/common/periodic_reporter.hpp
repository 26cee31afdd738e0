#pragma once
// Calls report() once per period on its own thread (the 1 Hz status line), so printing never
// happens on the loop thread.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "telemanip/common/realtime.hpp"

namespace telemanip {

class PeriodicReporter {
 public:
  PeriodicReporter(std::chrono::milliseconds period, std::function<void()> report)
      : thread_([this, period, report = std::move(report)] {
          run_as_normal_thread();  // never the loop's real-time priority
          std::unique_lock lock(mutex_);
          while (!cv_.wait_for(lock, period, [this] { return stop_; })) {
            lock.unlock();
            report();
            lock.lock();
          }
        }) {}
  ~PeriodicReporter() { stop(); }
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace telemanip
