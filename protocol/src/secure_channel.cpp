#include "telemanip/protocol/secure_channel.hpp"

#include <sodium.h>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace telemanip::protocol {

std::int64_t hello_retry_for(double round_trip_bound_s) {
  constexpr double kMarginS = 0.5;  // processing, scheduling and one tick either side
  return static_cast<std::int64_t>(std::llround((std::max(0.0, round_trip_bound_s) + kMarginS) * 1e9));
}

void SecureChannel::Outstanding::wipe() {
  sodium_memzero(secret.data(), secret.size());
  valid = false;
}

SecureChannel::SecureChannel(const Authenticator& auth, Role role, HandshakeConfig cfg)
    : auth_(auth), role_(role), cfg_(cfg) {}

SecureChannel::~SecureChannel() {
  for (auto& o : outstanding_) o.wipe();
}

void SecureChannel::random(std::span<std::uint8_t> out) const {
  if (cfg_.random_bytes != nullptr) {
    cfg_.random_bytes(out.data(), out.size());
  } else {
    randombytes_buf(out.data(), out.size());
  }
}

std::int64_t SecureChannel::wall_clock_ns() const {
  if (cfg_.wall_clock_ns != nullptr) return cfg_.wall_clock_ns();
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

SecureChannel::Slot SecureChannel::find(std::uint64_t session_id) const {
  if (session_id == 0) return Slot::kNone;
  if (live_.id() == session_id) return Slot::kLive;
  if (pending_[0].id() == session_id) return Slot::kPending0;
  if (pending_[1].id() == session_id) return Slot::kPending1;
  return Slot::kNone;
}

const SessionCipher& SecureChannel::cipher(Slot slot) const {
  switch (slot) {
    case Slot::kPending0:
      return pending_[0];
    case Slot::kPending1:
      return pending_[1];
    default:
      return live_;
  }
}

void SecureChannel::confirm(Slot slot) {
  if (slot != Slot::kPending0 && slot != Slot::kPending1) return;
  live_.take(pending_[slot == Slot::kPending0 ? 0 : 1]);
  for (auto& p : pending_) p.clear();  // the other answered HELLO lost the race
  ++counters_.sessions_confirmed;
}

std::span<const std::uint8_t> SecureChannel::poll(std::int64_t now_ns) {
  if (!secure() || role_ != Role::kInitiator) return {};
  const bool silent = !live_.empty() && now_ns - last_authentic_ns_ > cfg_.rekey_after_silence_ns;
  if (!live_.empty() && !retry_requested_ && !silent) return {};
  // A RETRY is answered at once (the responder is known to be up and to hold no session),
  // within its own rate; otherwise an unanswered HELLO is only resent after hello_retry_ns.
  const std::int64_t wait_ns = retry_requested_ ? cfg_.retry_interval_ns : cfg_.hello_retry_ns;
  if (have_sent_hello_ && now_ns - last_hello_ns_ < wait_ns) return {};
  // The previous HELLO stays answerable: its WELCOME may still be on the way.
  outstanding_[1].wipe();
  outstanding_[1] = outstanding_[0];
  Outstanding& o = outstanding_[0];
  random(o.secret);
  Hello h;
  random(h.nonce);
  h.ephemeral = public_key_of(o.secret);
  // Strictly increasing even if the wall clock stalls or steps back within this process.
  h.timestamp_ns = std::max(wall_clock_ns(), last_hello_timestamp_ns_ + 1);
  last_hello_timestamp_ns_ = h.timestamp_ns;
  o.hello = build_hello(auth_, h);
  o.hash = hash_of(o.hello);
  o.valid = true;
  have_sent_hello_ = true;
  last_hello_ns_ = now_ns;
  retry_requested_ = false;
  ++counters_.hellos_sent;
  return o.hello;
}

DecodeStatus SecureChannel::on_handshake(std::span<const std::uint8_t> d, std::int64_t now_ns,
                                         std::span<const std::uint8_t>& reply) {
  reply = {};
  if (!secure() || d.size() < 4) return d.size() < 4 ? DecodeStatus::kTruncated : DecodeStatus::kBadType;
  const std::uint8_t type = d[3];
  if (role_ == Role::kResponder && type == kTypeHello) return on_hello(d, now_ns, reply);
  if (role_ == Role::kInitiator && type == kTypeWelcome) return on_welcome(d, now_ns);
  if (role_ == Role::kInitiator && type == kTypeRetry) return on_retry(d);
  return DecodeStatus::kBadType;
}

bool SecureChannel::hello_rate_allows(std::int64_t now_ns) {
  // GCRA: one HELLO per hello_interval_ns sustained, hello_burst at once.
  const std::int64_t tat = std::max(hello_tat_ns_, now_ns);
  if (tat - now_ns > (cfg_.hello_burst - 1) * cfg_.hello_interval_ns) return false;
  hello_tat_ns_ = tat + cfg_.hello_interval_ns;
  return true;
}

DecodeStatus SecureChannel::on_hello(std::span<const std::uint8_t> d, std::int64_t now_ns,
                                     std::span<const std::uint8_t>& reply) {
  Hello h;
  if (auto s = parse_hello(auth_, d, h); s != DecodeStatus::kOk) return s;
  if (h.timestamp_ns <= newest_hello_timestamp_ns_) return DecodeStatus::kHandshakeReplay;
  if (!hello_rate_allows(now_ns)) return DecodeStatus::kRateLimited;
  newest_hello_timestamp_ns_ = h.timestamp_ns;
  SecretKey secret{};
  random(secret);
  Welcome w;
  random(w.nonce);
  w.ephemeral = public_key_of(secret);
  w.hello_hash = hash_of(d);
  welcome_ = build_welcome(auth_, w);
  SessionKeys keys;
  const bool ok = derive_session_keys(auth_, secret, h.ephemeral, d, welcome_, keys);
  sodium_memzero(secret.data(), secret.size());
  if (!ok) return DecodeStatus::kBadKey;
  pending_[pending_next_].assign(keys, Role::kResponder);
  pending_next_ = (pending_next_ + 1) % pending_.size();
  ++counters_.hellos_accepted;
  reply = welcome_;
  return DecodeStatus::kOk;
}

DecodeStatus SecureChannel::on_welcome(std::span<const std::uint8_t> d, std::int64_t now_ns) {
  Welcome w;
  if (auto s = parse_welcome(auth_, d, w); s != DecodeStatus::kOk) return s;
  Outstanding* match = nullptr;
  for (auto& o : outstanding_) {
    if (o.valid && sodium_memcmp(o.hash.data(), w.hello_hash.data(), o.hash.size()) == 0) match = &o;
  }
  if (match == nullptr) return DecodeStatus::kHandshakeReplay;
  SessionKeys keys;
  if (!derive_session_keys(auth_, match->secret, w.ephemeral, match->hello, d, keys)) {
    match->wipe();
    return DecodeStatus::kBadKey;
  }
  live_.assign(keys, Role::kInitiator);
  for (auto& o : outstanding_) o.wipe();  // forward secrecy: nothing left to recompute the keys from
  last_authentic_ns_ = now_ns;
  retry_requested_ = false;
  ++counters_.welcomes_accepted;
  return DecodeStatus::kOk;
}

DecodeStatus SecureChannel::on_retry(std::span<const std::uint8_t> d) {
  Retry r;
  if (auto s = parse_retry(auth_, d, r); s != DecodeStatus::kOk) return s;
  // Only a RETRY about the session in use now means anything; older ones are replays.
  if (live_.empty() || r.session_id != live_.id()) return DecodeStatus::kHandshakeReplay;
  retry_requested_ = true;
  ++counters_.retries_accepted;
  return DecodeStatus::kOk;
}

std::span<const std::uint8_t> SecureChannel::on_unknown_session(std::uint64_t session_id, std::int64_t now_ns) {
  // With a live session, data of another session is old or foreign: no answer.
  if (!secure() || role_ != Role::kResponder || !live_.empty() || session_id == 0) return {};
  if (have_sent_retry_ && now_ns - last_retry_ns_ < cfg_.retry_interval_ns) return {};
  Retry r;
  r.session_id = session_id;
  random(r.nonce);
  retry_ = build_retry(auth_, r);
  have_sent_retry_ = true;
  last_retry_ns_ = now_ns;
  ++counters_.retries_sent;
  return retry_;
}

JsonObject handshake_json(const SecureChannel& channel) {
  const auto& c = channel.counters();
  JsonObject o;
  o.add("mode", channel.secure() ? "psk_x25519_chacha20poly1305" : "insecure")
      .add("hellos_sent", c.hellos_sent)
      .add("hellos_accepted", c.hellos_accepted)
      .add("welcomes_accepted", c.welcomes_accepted)
      .add("retries_sent", c.retries_sent)
      .add("retries_accepted", c.retries_accepted)
      .add("sessions_confirmed", c.sessions_confirmed);
  return o;
}

void establish_in_process(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns) {
  if (!initiator.secure() || !responder.secure()) return;
  const auto hello = initiator.poll(now_ns);
  std::span<const std::uint8_t> welcome;
  std::span<const std::uint8_t> none;
  if (responder.on_handshake(hello, now_ns, welcome) != DecodeStatus::kOk ||
      initiator.on_handshake(welcome, now_ns, none) != DecodeStatus::kOk) {
    return;
  }
  responder.confirm(responder.find(initiator.live().id()));
}

}  // namespace telemanip::protocol
