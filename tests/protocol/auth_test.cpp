#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

using namespace telemanip;
using namespace telemanip::protocol;

namespace {
std::string temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("telemanip_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}
Key key_of(std::uint8_t fill) {
  Key k{};
  k.fill(fill);
  return k;
}
std::vector<std::uint8_t> sealed_command(MessageSender& s, std::int64_t now_ns, double gamma = 0.1) {
  CommandMsg m;
  m.gamma_l_rad = gamma;
  auto b = s.seal(m, now_ns);
  return {b.begin(), b.end()};
}
}  // namespace

TEST(KeyFile, KeygenWritesMode0600AndLoads) {
  const auto path = temp_path("k1.key");
  std::filesystem::remove(path);
  write_new_key_file(path);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600);
  const Key a = load_key_file(path);
  EXPECT_NE(a, Key{});
  EXPECT_THROW(write_new_key_file(path), ConfigError);  // never overwrites a key
}

TEST(KeyFile, MissingOrMalformedIsConfigError) {
  EXPECT_THROW(load_key_file(temp_path("does_not_exist.key")), ConfigError);
  const auto path = temp_path("bad.key");
  std::ofstream(path) << "nothex\n";
  EXPECT_THROW(load_key_file(path), ConfigError);
}

TEST(Receiver, AcceptsValidAndRejectsBadMac) {
  Authenticator good(key_of(1)), other(key_of(2));
  MessageSender tx(good, 11), spoofer(other, 12);
  MessageReceiver<CommandMsg> rx(good);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 100), 100), DecodeStatus::kOk);
  EXPECT_EQ(rx.on_datagram(sealed_command(spoofer, 200), 200), DecodeStatus::kBadMac);
  auto tampered = sealed_command(tx, 300);
  tampered[kHeaderSize] ^= 0x01;  // flip one payload bit
  EXPECT_EQ(rx.on_datagram(tampered, 300), DecodeStatus::kBadMac);
  EXPECT_EQ(rx.counters().accepted, 1u);
  EXPECT_EQ(rx.counters().rejected_for(DecodeStatus::kBadMac), 2u);
  EXPECT_EQ(rx.counters().datagrams, 3u);
}

TEST(Receiver, RejectsReplayAndKeepsNewest) {
  Authenticator auth(key_of(1));
  MessageSender tx(auth, 11);
  MessageReceiver<CommandMsg> rx(auth);
  const auto first = sealed_command(tx, 100, 0.1);
  const auto second = sealed_command(tx, 200, 0.2);
  EXPECT_EQ(rx.on_datagram(second, 250), DecodeStatus::kOk);
  EXPECT_EQ(rx.on_datagram(first, 260), DecodeStatus::kReplay);   // reordered: older
  EXPECT_EQ(rx.on_datagram(second, 270), DecodeStatus::kReplay);  // duplicate
  EXPECT_DOUBLE_EQ(rx.newest().gamma_l_rad, 0.2);
  EXPECT_EQ(rx.counters().stale, 1u);
  EXPECT_EQ(rx.counters().duplicate, 1u);
}

TEST(Receiver, AdoptsRestartedPeerButNeverAnOldSession) {
  Authenticator auth(key_of(1));
  MessageSender first_run(auth, 11), second_run(auth, 22);
  MessageReceiver<CommandMsg> rx(auth, 1'000'000'000);
  const auto old_capture = sealed_command(first_run, 1000);
  ASSERT_EQ(rx.on_datagram(old_capture, 1000), DecodeStatus::kOk);
  ASSERT_EQ(rx.on_datagram(sealed_command(first_run, 2000), 2000), DecodeStatus::kOk);
  // The peer restarts (newer send clock): adopted at once.
  EXPECT_EQ(rx.on_datagram(sealed_command(second_run, 5000), 5000), DecodeStatus::kOk);
  EXPECT_EQ(rx.session_id(), 22u);
  EXPECT_EQ(rx.counters().sessions_adopted, 2u);
  // Replaying the first run's capture, even after a long silence, never switches back.
  EXPECT_EQ(rx.on_datagram(old_capture, 10'000'000'000), DecodeStatus::kRetiredSession);
  EXPECT_EQ(rx.session_id(), 22u);
}

TEST(Receiver, UnknownSessionOlderThanLiveOneIsStale) {
  Authenticator auth(key_of(1));
  MessageSender live(auth, 11), recorded(auth, 33);
  MessageReceiver<CommandMsg> rx(auth, 1'000'000'000);
  const auto capture = sealed_command(recorded, 50);  // captured long ago, never seen here
  ASSERT_EQ(rx.on_datagram(sealed_command(live, 1000), 1000), DecodeStatus::kOk);
  EXPECT_EQ(rx.on_datagram(capture, 1100), DecodeStatus::kStaleSession);
  EXPECT_EQ(rx.session_id(), 11u);
}

TEST(Receiver, InsecureModeAcceptsWithoutKey) {
  Authenticator insecure(std::nullopt);
  MessageSender tx(insecure, 5);
  MessageReceiver<CommandMsg> rx(insecure);
  EXPECT_FALSE(insecure.secure());
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kOk);
}

TEST(Receiver, KeyedReceiverRejectsInsecureSender) {
  Authenticator insecure(std::nullopt), keyed(key_of(3));
  MessageSender tx(insecure, 5);
  MessageReceiver<CommandMsg> rx(keyed);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kBadMac);
}
