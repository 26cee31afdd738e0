#pragma once
// A byte stream to a device: a serial port, a TCP connection or a pseudo-terminal, all one
// file descriptor. Reads wait at most a timeout; nothing here throws after opening.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace telemanip::devices {

class ByteStream {
 public:
  explicit ByteStream(int fd, std::string description);
  ~ByteStream();
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;

  // Up to out.size() bytes, waiting at most timeout_ms for the first: > 0 bytes read, 0 on
  // timeout, -1 when the other end closed or the descriptor failed (the stream is then dead).
  long read_some(std::span<std::uint8_t> out, int timeout_ms);
  // All bytes, or false (peer gone, or not writable within timeout_ms).
  bool write_all(std::span<const std::uint8_t> bytes, int timeout_ms = 1000);
  bool write_all(std::string_view text, int timeout_ms = 1000);
  // Discards what is queued for reading now (termios flush on a tty, a drain otherwise).
  void discard_input();
  bool alive() const { return fd_ >= 0; }
  const std::string& description() const { return description_; }
  int fd() const { return fd_; }

 private:
  void kill();
  int fd_;
  std::string description_;
};

// Opens "tcp:HOST:PORT" (TCP_NODELAY set at IPPROTO_TCP) or a device path (a serial port or
// a pty, set raw: 115200 8N1, no flow control, no ISTRIP/ICRNL/OPOST/echo). Returns null and
// sets why on failure (never throws).
std::unique_ptr<ByteStream> open_byte_stream(const std::string& spec, std::string& why, int connect_timeout_ms = 1000);

// Sets a tty descriptor raw at 115200 8N1 (the SDH2's and the DSACON32m's line settings).
bool make_raw_115200(int fd, std::string& why);

// The emulator's side of a device: the master end of a fresh pty (raw), and the slave's path
// for the driver to open.
struct PtyEnd {
  int master_fd = -1;
  std::string slave_path;
};
PtyEnd open_pty_master(std::string& why);

// A listening TCP socket on host:port (port 0: any; port_out says which); -1 on failure.
int listen_tcp(const std::string& host, int port, int& port_out, std::string& why);

}  // namespace telemanip::devices
