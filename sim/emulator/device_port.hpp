#pragma once
// The emulator's end of one device line: a pty (with a stable symlink the driver opens, like
// /dev/ttyUSB0) or a TCP port, carrying bytes at the line's rate in both directions (115200
// 8N1: 86.8 us per byte) and injecting the line faults a test asks for.
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <span>
#include <string>

namespace telemanip::emulator {

constexpr std::int64_t kByteNs115200 = 86'806;  // 10 bits per byte at 115200 baud

struct LineFaults {
  double drop_byte_probability = 0.0;     // each outgoing byte lost with this probability
  double garbage_byte_probability = 0.0;  // a random byte inserted before each outgoing byte
  bool stalled = false;                   // nothing goes out (queued bytes wait)
};

class DevicePort {
 public:
  // "pty:LINK" (LINK becomes a symlink to the pty's slave) or "tcp:HOST:PORT". Throws
  // ConfigError with one line when it cannot be opened.
  DevicePort(const std::string& spec, std::int64_t byte_ns, std::uint64_t seed);
  ~DevicePort();
  DevicePort(const DevicePort&) = delete;
  DevicePort& operator=(const DevicePort&) = delete;

  // Where a driver connects: the symlink, or tcp:HOST:PORT with the port bound.
  const std::string& address() const { return address_; }
  // The pty's slave path now (empty for TCP).
  const std::string& pty_path() const { return pty_path_; }

  // Accepts, reads what arrived, writes what is due; call every emulator tick.
  void service(std::int64_t now_ns);
  // Input that has "arrived" over the wire by now (at most one byte per byte time).
  std::size_t take_input(std::span<std::uint8_t> out);
  void send(std::span<const std::uint8_t> bytes);
  void send(std::string_view text);
  bool tx_idle() const { return tx_.empty(); }
  bool connected() const { return peer_fd_ >= 0; }
  // Cable pulled: the line goes away now and comes back after down_s.
  void disconnect(std::int64_t now_ns, double down_s);
  LineFaults faults;
  // A new driver connection since the last call (the firmware resets its line state).
  bool take_reconnected();
  std::uint64_t connections() const { return connections_; }

 private:
  void open_line();
  void close_line();
  std::string spec_, address_, pty_path_, link_path_;
  std::int64_t byte_ns_;
  int listen_fd_ = -1;  // TCP
  int peer_fd_ = -1;    // the pty master, or the accepted TCP connection
  bool is_pty_ = false;
  std::int64_t down_until_ns_ = -1;
  std::deque<std::uint8_t> rx_, tx_;
  std::int64_t rx_clock_ns_ = 0, tx_clock_ns_ = 0;  // when the last byte queued is carried
  std::int64_t now_ns_ = 0;                         // the newest service() time
  std::size_t rx_ready_ = 0;                        // bytes of rx_ that have arrived
  bool reconnected_ = false;
  std::uint64_t connections_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace telemanip::emulator
