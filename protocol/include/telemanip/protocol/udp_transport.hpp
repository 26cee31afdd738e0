#pragma once
// Non-blocking UDP socket with Boost.Asio. No thread, no handler: the owner's loop calls
// receive() until it returns 0 (drain), and send() per datagram.
#include <memory>
#include <optional>

#include "telemanip/common/endpoint.hpp"
#include "telemanip/protocol/datagram_transport.hpp"

namespace telemanip::protocol {

struct UdpCounters {
  std::uint64_t send_errors = 0;
  std::uint64_t receive_errors = 0;
};

class UdpTransport final : public DatagramTransport {
 public:
  // Binds to `bind` (port 0 = any free port); peer may be empty until reply_to_last_sender().
  // Throws ConfigError with one line when the address is bad or the port is in use.
  UdpTransport(const Endpoint& bind, const std::optional<Endpoint>& peer);
  ~UdpTransport() override;

  bool send(std::span<const std::uint8_t> datagram) override;
  std::size_t receive(std::span<std::uint8_t> buf) override;
  PeerAddress last_sender() const override;
  bool send_to(const PeerAddress& to, std::span<const std::uint8_t> datagram) override;
  void reply_to_last_sender() override;
  bool has_peer() const override;
  std::string peer_string() const override;
  // The peer as a plain value (copyable into a loop snapshot), and its text for a log line.
  PeerAddress peer_address() const;
  static std::string to_string(const PeerAddress& a);
  std::uint16_t local_port() const;
  // The socket's descriptor, for a loop that waits on it (never read from it directly).
  int native_fd();
  const UdpCounters& counters() const { return counters_; }
  // After each datagram leaves, give the CPU to whatever is runnable (sched_yield). When both
  // stations share a host, the scheduler usually queues the woken receiver on the sender's CPU
  // (waking an idle vCPU costs ~75 us on a VM), where it would wait for the rest of the sender's
  // tick (the remote's MuJoCo step); yielding lets it take the datagram at once. Alone on a
  // CPU it is one syscall, under SCHED_FIFO it yields only to the same priority.
  void set_yield_after_send(bool yield) { yield_after_send_ = yield; }

 private:
  bool sent(bool ok);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  UdpCounters counters_;
  bool yield_after_send_ = false;
};

}  // namespace telemanip::protocol
