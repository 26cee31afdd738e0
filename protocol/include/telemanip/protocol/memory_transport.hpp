#pragma once
// An in-process datagram pipe for the virtual-time runner and tests: two endpoints, each
// receiving what the other sends, in send order. The shim in front of it provides the delay.
#include <array>
#include <cstring>
#include <deque>
#include <memory>
#include <vector>

#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/datagram_transport.hpp"

namespace telemanip::protocol {

class MemoryPipe {
 public:
  class End final : public DatagramTransport {
   public:
    bool send(std::span<const std::uint8_t> d) override {
      peer_->inbox_.emplace_back(d.begin(), d.end());
      return true;
    }
    std::size_t receive(std::span<std::uint8_t> buf) override {
      if (inbox_.empty()) return 0;
      const auto& d = inbox_.front();
      const std::size_t n = std::min(d.size(), buf.size());
      std::memcpy(buf.data(), d.data(), n);
      inbox_.pop_front();
      return n == 0 ? 1 : n;
    }
    PeerAddress last_sender() const override { return {}; }
    bool send_to(const PeerAddress&, std::span<const std::uint8_t> d) override { return send(d); }
    void reply_to_last_sender() override {}
    bool has_peer() const override { return true; }
    std::string peer_string() const override { return "memory"; }
    // Lets a test inject arbitrary bytes as if they came off the wire.
    void inject(std::span<const std::uint8_t> d) { inbox_.emplace_back(d.begin(), d.end()); }

   private:
    friend class MemoryPipe;
    End* peer_ = nullptr;
    std::deque<std::vector<std::uint8_t>> inbox_;
  };

  MemoryPipe() {
    a_.peer_ = &b_;
    b_.peer_ = &a_;
  }
  End& a() { return a_; }
  End& b() { return b_; }

 private:
  End a_;
  End b_;
};

}  // namespace telemanip::protocol
