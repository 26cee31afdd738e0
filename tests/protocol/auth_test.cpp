#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <limits>

#include <gtest/gtest.h>

#include "keyed_pair.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

using namespace telemanip;
using namespace telemanip::protocol;
using telemanip::protocol::testing::key_of;
using telemanip::protocol::testing::KeyedPair;
using telemanip::protocol::testing::kMs;
using telemanip::protocol::testing::sealed_command;

namespace {
std::string temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("telemanip_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}
}  // namespace

TEST(KeyFile, KeygenWritesMode0600AndLoads) {
  const auto path = temp_path("k1.key");
  std::filesystem::remove(path);
  write_new_key_file(path);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600);
  const auto a = load_key_file(path);
  ASSERT_TRUE(a.has_value());
  EXPECT_NE(*a, Key{});
  EXPECT_THROW(write_new_key_file(path), ConfigError);  // never overwrites a key
}

namespace {
std::string write_private(const std::string& name, const std::string& text, mode_t mode = 0600) {
  const auto path = temp_path(name);
  std::filesystem::remove(path);
  std::ofstream(path) << text;
  chmod(path.c_str(), mode);
  return path;
}
std::string config_error_of(const std::string& path) {
  try {
    load_key_file(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
const std::string kHexKey(64, 'a');
}  // namespace

TEST(KeyFile, MissingOrMalformedIsConfigError) {
  EXPECT_THROW(load_key_file(temp_path("does_not_exist.key")), ConfigError);
  EXPECT_THROW(load_key_file(write_private("bad.key", "nothex\n")), ConfigError);
  EXPECT_NO_THROW(load_key_file(write_private("good.key", kHexKey + "\n")));
  EXPECT_NO_THROW(load_key_file(write_private("good_no_newline.key", kHexKey)));
}

TEST(KeyFile, AKeyReadableByGroupOrOthersIsRefused) {
  for (mode_t mode : {0640, 0604, 0644, 0620}) {
    const auto msg = config_error_of(write_private("open.key", kHexKey + "\n", mode));
    EXPECT_NE(msg.find("chmod 600"), std::string::npos) << std::oct << mode << ": " << msg;
  }
}

TEST(KeyFile, TrailingContentIsRefused) {
  for (const std::string& extra :
       {std::string("\nsecond line\n"), std::string("00\n"), std::string(" \n"), std::string("\n\n")}) {
    EXPECT_NE(config_error_of(write_private("trailing.key", kHexKey + extra)).find("exactly 64 hex"), std::string::npos)
        << extra;
  }
}

TEST(KeyFile, KeygenIsAtomicAndAnInterruptedOneDoesNotBlockTheNext) {
  const auto path = temp_path("atomic.key");
  std::filesystem::remove(path);
  // What an interrupted keygen leaves now: at most a temporary file beside the key's name.
  write_private("atomic.key.tmpAbC123", "0123");
  write_new_key_file(path);
  EXPECT_NO_THROW(load_key_file(path));
  EXPECT_THROW(write_new_key_file(path), ConfigError);  // never overwrites a key
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    const auto name = e.path().filename().string();
    EXPECT_FALSE(name.rfind("atomic.key.tmp", 0) == 0 && name != "atomic.key.tmpAbC123") << "left behind: " << name;
  }
}

TEST(KeyFile, WipeKeyZeroesAndEmpties) {
  std::optional<Key> k = key_of(0x5a);
  Key* storage = &*k;
  wipe_key(k);
  EXPECT_FALSE(k.has_value());
  EXPECT_EQ(*storage, Key{});  // the bytes the optional held are zero (its storage outlives reset())
}

TEST(KeyFile, TheWipeGuardWipesOnAnError) {
  std::optional<Key> key = key_of(7);
  const std::uint8_t* bytes = key->data();
  try {
    const KeyWipeGuard guard(key);
    throw ConfigError("the port is busy");
  } catch (const ConfigError&) {
  }
  EXPECT_FALSE(key.has_value());
  EXPECT_TRUE(std::all_of(bytes, bytes + kKeySize, [](std::uint8_t b) { return b == 0; }));
}

TEST(Receiver, CommandsDelayedBeyondTheBoundAreTooLateAndMoveNothing) {
  // Commands withheld for 3 s and delivered 20 s later (a relay that holds packets back, or an attacker):
  // authentic and newer than anything accepted, but beyond the delay condition (3) assumes.
  KeyedPair pair(key_of(1));
  MessageSender tx(pair.initiator, 11);
  MessageReceiver<CommandMsg> rx(pair.responder);
  rx.set_delay_bound(0.65);
  std::vector<std::vector<std::uint8_t>> withheld;
  for (int i = 0; i < 350; ++i) {  // every 10 ms: the last 3 s withheld
    const std::int64_t sent = 1000 * kMs + i * 10 * kMs;
    if (i < 50) {
      ASSERT_EQ(rx.on_datagram(sealed_command(tx, sent, 0.01 * i), sent + 200 * kMs), DecodeStatus::kOk) << i;
    } else {
      withheld.push_back(sealed_command(tx, sent, 1.0));
    }
  }
  const double gamma_before = rx.newest().gamma_l_rad;
  rx.take_fresh();
  for (std::size_t i = 0; i < withheld.size(); ++i)
    EXPECT_EQ(rx.on_datagram(withheld[i], 24'500 * kMs + static_cast<std::int64_t>(i) * kMs), DecodeStatus::kTooLate);
  EXPECT_EQ(rx.newest().gamma_l_rad, gamma_before);
  EXPECT_EQ(rx.counters().rejected_for(DecodeStatus::kTooLate), withheld.size());
  EXPECT_FALSE(rx.is_fresh()) << "a refused command must not count as a new one (the watchdog)";
  // The live stream, at its own delay, is accepted again (its sequence is past the withheld ones).
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 25'000 * kMs, 0.2), 25'200 * kMs), DecodeStatus::kOk);
  EXPECT_EQ(rx.newest().gamma_l_rad, 0.2);
}

TEST(Receiver, AcceptsValidAndRejectsTamperedOrForged) {
  KeyedPair pair(key_of(1));
  MessageSender tx(pair.initiator, 11);
  MessageReceiver<CommandMsg> rx(pair.responder);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 100), 100), DecodeStatus::kOk);
  auto tampered = sealed_command(tx, 300);
  tampered[kHeaderSize] ^= 0x01;  // flip one (encrypted) payload bit
  EXPECT_EQ(rx.on_datagram(tampered, 300), DecodeStatus::kBadMac);
  auto retimed = sealed_command(tx, 400);
  retimed[20] ^= 0x01;  // the send time is in the clear but authenticated (associated data)
  EXPECT_EQ(rx.on_datagram(retimed, 400), DecodeStatus::kBadMac);
  // Someone with another PSK who copies the live session id still fails the tag.
  KeyedPair other(key_of(2));
  MessageSender spoofer(other.initiator, 12);
  auto forged = sealed_command(spoofer, 500);
  std::copy_n(tampered.begin() + 4, 8, forged.begin() + 4);
  EXPECT_EQ(rx.on_datagram(forged, 500), DecodeStatus::kBadMac);
  EXPECT_EQ(rx.on_datagram(sealed_command(spoofer, 600), 600), DecodeStatus::kUnknownSession);
  EXPECT_EQ(rx.counters().accepted, 1u);
  EXPECT_EQ(rx.counters().rejected_for(DecodeStatus::kBadMac), 3u);
  EXPECT_EQ(rx.counters().datagrams, 5u);
}

TEST(Receiver, NoPlaintextIsLeftInTheScratchBuffer) {
  KeyedPair pair(key_of(1));
  MessageSender tx(pair.initiator, 11);
  MessageReceiver<CommandMsg> rx(pair.responder);
  const DatagramBuffer zeros{};
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 100, 0.75), 100), DecodeStatus::kOk);
  EXPECT_EQ(rx.newest().gamma_l_rad, 0.75);  // the value lives on in the message only
  EXPECT_EQ(rx.plaintext_scratch(), zeros);
  // Opened but refused (a non-finite field, sealed by the genuine sender): wiped as well.
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 200, std::numeric_limits<double>::quiet_NaN()), 200),
            DecodeStatus::kNonFinite);
  EXPECT_EQ(rx.plaintext_scratch(), zeros);
}

TEST(Receiver, ThePayloadIsEncrypted) {
  KeyedPair pair(key_of(1));
  MessageSender tx(pair.initiator, 11);
  CommandMsg m;
  m.gamma_l_rad = 0.123456789;
  m.q_l_rad = -1.5;
  const auto sealed = tx.seal(m, 1);
  DatagramBuffer clear{};
  encode(CommandMsg{{pair.initiator.live().id(), 1, 1}, m.gamma_l_rad, m.q_l_rad}, clear);
  EXPECT_TRUE(std::equal(sealed.begin(), sealed.begin() + kHeaderSize, clear.begin()));  // header in clear
  EXPECT_FALSE(std::equal(sealed.begin() + kHeaderSize, sealed.begin() + kHeaderSize + kCommandPayloadSize,
                          clear.begin() + kHeaderSize));
}

TEST(Receiver, RejectsReplayAndKeepsNewest) {
  KeyedPair pair(key_of(1));
  MessageSender tx(pair.initiator, 11);
  MessageReceiver<CommandMsg> rx(pair.responder);
  const auto first = sealed_command(tx, 100, 0.1);
  const auto second = sealed_command(tx, 200, 0.2);
  EXPECT_EQ(rx.on_datagram(second, 250), DecodeStatus::kOk);
  EXPECT_EQ(rx.on_datagram(first, 260), DecodeStatus::kReplay);   // reordered: older
  EXPECT_EQ(rx.on_datagram(second, 270), DecodeStatus::kReplay);  // duplicate
  EXPECT_DOUBLE_EQ(rx.newest().gamma_l_rad, 0.2);
  EXPECT_EQ(rx.counters().stale, 1u);
  EXPECT_EQ(rx.counters().duplicate, 1u);
}

TEST(Receiver, InsecureModeAdoptsRestartedPeerButNeverAnOldSession) {
  KeyedPair pair(std::nullopt);
  MessageSender first_run(pair.initiator, 11), second_run(pair.initiator, 22);
  MessageReceiver<CommandMsg> rx(pair.responder, 1'000'000'000);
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

TEST(Receiver, InsecureModeUnknownSessionOlderThanLiveOneIsStale) {
  KeyedPair pair(std::nullopt);
  MessageSender live(pair.initiator, 11), recorded(pair.initiator, 33);
  MessageReceiver<CommandMsg> rx(pair.responder, 1'000'000'000);
  const auto capture = sealed_command(recorded, 50);  // captured long ago, never seen here
  ASSERT_EQ(rx.on_datagram(sealed_command(live, 1000), 1000), DecodeStatus::kOk);
  EXPECT_EQ(rx.on_datagram(capture, 1100), DecodeStatus::kStaleSession);
  EXPECT_EQ(rx.session_id(), 11u);
}

TEST(Receiver, InsecureModeAcceptsWithoutKeyAndSendsInClear) {
  KeyedPair pair(std::nullopt);
  MessageSender tx(pair.initiator, 5);
  MessageReceiver<CommandMsg> rx(pair.responder);
  EXPECT_FALSE(pair.auth.secure());
  const auto d = sealed_command(tx, 1, 0.5);
  EXPECT_EQ(rx.on_datagram(d, 1), DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(rx.newest().gamma_l_rad, 0.5);
  EXPECT_TRUE(std::all_of(d.end() - kTagSize, d.end(), [](std::uint8_t b) { return b == 0; }));
}

TEST(Receiver, KeyedReceiverRejectsInsecureSender) {
  KeyedPair insecure(std::nullopt), keyed(key_of(3));
  MessageSender tx(insecure.initiator, 5);
  MessageReceiver<CommandMsg> rx(keyed.responder);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kUnknownSession);
}

TEST(Sender, NothingLeavesBeforeASessionExists) {
  Authenticator auth(key_of(1));
  SecureChannel alone(auth, Role::kInitiator);
  MessageSender tx(alone, 11);
  EXPECT_TRUE(tx.seal(CommandMsg{}, 1).empty());
}

TEST(Receiver, InsecureModeRetiresTheLiveSessionAndForgetsOnlyAfter16More) {
  // --insecure keeps v1's adoption rule; its memory of retired sessions is a ring of 16. This
  // pins both edges: the session a newer one replaced is refused at once, and is forgotten
  // (adoptable again with a newer clock) only after 16 further sessions. Sealed mode has no
  // such ring: an old session's keys are gone.
  KeyedPair pair(std::nullopt);
  MessageReceiver<CommandMsg> rx(pair.responder, 1'000'000'000);
  MessageSender first(pair.initiator, 1000);
  std::int64_t t = 1000;
  ASSERT_EQ(rx.on_datagram(sealed_command(first, t), t), DecodeStatus::kOk);
  MessageSender second(pair.initiator, 2000);
  t += 1000;
  ASSERT_EQ(rx.on_datagram(sealed_command(second, t), t), DecodeStatus::kOk);  // newer clock: adopted
  t += 1000;
  EXPECT_EQ(rx.on_datagram(sealed_command(first, t), t), DecodeStatus::kRetiredSession);
  for (std::uint64_t id = 3000; id < 3000 + 16; ++id) {
    MessageSender s(pair.initiator, id);
    t += 1000;
    ASSERT_EQ(rx.on_datagram(sealed_command(s, t), t), DecodeStatus::kOk);
  }
  t += 1000;
  EXPECT_EQ(rx.on_datagram(sealed_command(first, t), t), DecodeStatus::kOk);  // evicted from the ring
  EXPECT_EQ(rx.counters().sessions_adopted, 19u);
}
