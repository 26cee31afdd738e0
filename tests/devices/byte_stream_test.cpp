// The byte streams over a pty pair and over TCP: raw bytes both ways (no line-discipline
// rewriting, bit 7 kept), a timeout that returns, and a closed far end that reads as dead.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "telemanip/devices/io/byte_stream.hpp"

using namespace telemanip::devices;

TEST(ByteStream, APtyCarriesEveryByteValueUnchanged) {
  std::string why;
  PtyEnd end = open_pty_master(why);
  ASSERT_GE(end.master_fd, 0) << why;
  auto driver = open_byte_stream(end.slave_path, why);
  ASSERT_TRUE(driver) << why;
  ByteStream emulator(end.master_fd, "master");
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<std::uint8_t>(i);  // \r, \n, 0x11, 0xAA ...
  ASSERT_TRUE(emulator.write_all(all));
  std::vector<std::uint8_t> got;
  std::uint8_t buf[512];
  while (got.size() < all.size()) {
    const long n = driver->read_some(buf, 1000);
    ASSERT_GT(n, 0);
    got.insert(got.end(), buf, buf + n);
  }
  EXPECT_EQ(got, all);
  ASSERT_TRUE(driver->write_all(all));
  got.clear();
  while (got.size() < all.size()) {
    const long n = emulator.read_some(buf, 1000);
    ASSERT_GT(n, 0);
    got.insert(got.end(), buf, buf + n);
  }
  EXPECT_EQ(got, all);
  EXPECT_EQ(driver->read_some(buf, 10), 0);  // nothing queued: a timeout, not an error
}

TEST(ByteStream, ClosingTheEmulatorsEndReadsAsDead) {
  std::string why;
  PtyEnd end = open_pty_master(why);
  ASSERT_GE(end.master_fd, 0) << why;
  auto driver = open_byte_stream(end.slave_path, why);
  ASSERT_TRUE(driver) << why;
  ::close(end.master_fd);
  std::uint8_t buf[16];
  EXPECT_EQ(driver->read_some(buf, 1000), -1);
  EXPECT_FALSE(driver->alive());
}

TEST(ByteStream, TcpConnectsSendsAndSeesTheClose) {
  std::string why;
  int port = 0;
  const int listener = listen_tcp("127.0.0.1", 0, port, why);
  ASSERT_GE(listener, 0) << why;
  auto client = open_byte_stream("tcp:127.0.0.1:" + std::to_string(port), why);
  ASSERT_TRUE(client) << why;
  const int server = ::accept(listener, nullptr, nullptr);
  ASSERT_GE(server, 0);
  ByteStream served(server, "server");
  ASSERT_TRUE(client->write_all(std::string_view("ver\r\n")));
  std::uint8_t buf[16];
  const long n = served.read_some(buf, 1000);
  ASSERT_EQ(n, 5);
  served.write_all(std::string_view("VER=0.0.3.3\n"));
  EXPECT_GT(client->read_some(buf, 1000), 0);
  ::shutdown(server, SHUT_RDWR);
  while (client->read_some(buf, 1000) > 0) {
  }
  EXPECT_FALSE(client->alive());
  ::close(listener);
}

TEST(ByteStream, OpeningAMissingPortSaysWhy) {
  std::string why;
  EXPECT_FALSE(open_byte_stream("/dev/does-not-exist", why));
  EXPECT_NE(why.find("/dev/does-not-exist"), std::string::npos);
  EXPECT_FALSE(open_byte_stream("tcp:127.0.0.1", why));
  EXPECT_NE(why.find("HOST:PORT"), std::string::npos);
}
