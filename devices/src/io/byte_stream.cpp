#include "telemanip/devices/io/byte_stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace telemanip::devices {

ByteStream::ByteStream(int fd, std::string description) : fd_(fd), description_(std::move(description)) {}

ByteStream::~ByteStream() {
  kill();
}

void ByteStream::kill() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

long ByteStream::read_some(std::span<std::uint8_t> out, int timeout_ms) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r == 0) return 0;
  if (r < 0) return errno == EINTR ? 0 : (kill(), -1);
  if (!(p.revents & POLLIN) && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) {
    kill();
    return -1;
  }
  const ssize_t n = ::read(fd_, out.data(), out.size());
  if (n > 0) return n;
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  kill();  // 0 = end of stream; EIO = the pty's other side closed
  return -1;
}

bool ByteStream::write_all(std::span<const std::uint8_t> bytes, int timeout_ms) {
  while (!bytes.empty()) {
    if (fd_ < 0) return false;
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes = bytes.subspan(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return false;
      continue;
    }
    kill();
    return false;
  }
  return true;
}

bool ByteStream::write_all(std::string_view text, int timeout_ms) {
  return write_all(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                   timeout_ms);
}

void ByteStream::discard_input() {
  if (fd_ < 0) return;
  if (::isatty(fd_)) ::tcflush(fd_, TCIFLUSH);
  std::uint8_t sink[512];
  while (read_some(sink, 0) > 0) {
  }
}

bool make_raw_115200(int fd, std::string& why) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    why = std::string("tcgetattr: ") + std::strerror(errno);
    return false;
  }
  ::cfmakeraw(&t);  // no ICANON/ECHO/ISIG, no OPOST, no ICRNL/INLCR/IGNCR, CS8
  t.c_iflag &= ~static_cast<tcflag_t>(ISTRIP | IXON | IXOFF | IXANY);  // ISTRIP clears bit 7 (SDHLib bug 1011)
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, B115200);
  ::cfsetospeed(&t, B115200);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    why = std::string("tcsetattr: ") + std::strerror(errno);
    return false;
  }
  return true;
}

namespace {
std::unique_ptr<ByteStream> open_tty(const std::string& path, std::string& why) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    why = path + ": " + std::strerror(errno) +
          (errno == EACCES ? " (add yourself to the dialout group: sudo usermod -aG dialout $USER)" : "");
    return nullptr;
  }
  if (!make_raw_115200(fd, why)) {
    ::close(fd);
    why = path + ": " + why;
    return nullptr;
  }
  return std::make_unique<ByteStream>(fd, path);
}

std::unique_ptr<ByteStream> open_tcp(const std::string& host_port, std::string& why, int timeout_ms) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos) {
    why = "tcp:" + host_port + ": expected tcp:HOST:PORT";
    return nullptr;
  }
  const std::string host = host_port.substr(0, colon), port = host_port.substr(colon + 1);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int e = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &res); e != 0) {
    why = "tcp:" + host_port + ": " + ::gai_strerror(e);
    return nullptr;
  }
  int fd = -1;
  for (addrinfo* a = res; a && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0 && errno != EINPROGRESS) {
      why = std::strerror(errno);
      ::close(fd);
      fd = -1;
      continue;
    }
    pollfd p{fd, POLLOUT, 0};
    int err = 0;
    socklen_t len = sizeof err;
    if (::poll(&p, 1, timeout_ms) != 1 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
      why = err ? std::strerror(err) : "connect timed out";
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(res);
  if (fd < 0) {
    why = "tcp:" + host_port + ": " + why;
    return nullptr;
  }
  const int one = 1;
  // At IPPROTO_TCP: SDHLib sets it at SOL_SOCKET, which Linux refuses, so its lines wait for
  // Nagle's 40 ms.
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return std::make_unique<ByteStream>(fd, "tcp:" + host_port);
}
}  // namespace

std::unique_ptr<ByteStream> open_byte_stream(const std::string& spec, std::string& why, int connect_timeout_ms) {
  if (spec.rfind("tcp:", 0) == 0) return open_tcp(spec.substr(4), why, connect_timeout_ms);
  return open_tty(spec, why);
}

PtyEnd open_pty_master(std::string& why) {
  PtyEnd end;
  int slave = -1;
  char name[256] = {};
  if (::openpty(&end.master_fd, &slave, name, nullptr, nullptr) != 0) {
    why = std::string("openpty: ") + std::strerror(errno);
    return {};
  }
  // The master stays raw too, so that the line discipline never rewrites a byte.
  make_raw_115200(end.master_fd, why);
  make_raw_115200(slave, why);
  ::fcntl(end.master_fd, F_SETFL, ::fcntl(end.master_fd, F_GETFL) | O_NONBLOCK);
  ::fcntl(end.master_fd, F_SETFD, FD_CLOEXEC);
  ::close(slave);  // the driver opens it by name; until then the master reads EIO
  end.slave_path = name;
  return end;
}

int listen_tcp(const std::string& host, int port, int& port_out, std::string& why) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    why = std::strerror(errno);
    return -1;
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    why = host + ": not an IPv4 address";
    ::close(fd);
    return -1;
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) {
    why = host + ":" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port_out = ntohs(a.sin_port);
  return fd;
}

}  // namespace telemanip::devices
