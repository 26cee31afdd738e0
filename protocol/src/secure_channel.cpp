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

namespace {
Identity or_default(const Identity& id, std::string_view name) {
  return id == Identity{} ? identity_from_name(name, "identity") : id;
}
}  // namespace

SecureChannel::SecureChannel(const Authenticator& auth, Role role, HandshakeConfig cfg)
    : auth_(auth),
      role_(role),
      cfg_(cfg),
      own_identity_(
          or_default(cfg.own_identity, role == Role::kInitiator ? kDefaultLocalIdentity : kDefaultRemoteIdentity)),
      peer_identity_(or_default(cfg.peer_identity, kDefaultRemoteIdentity)),
      budgets_(cfg.per_source),
      cookies_(cfg.random_bytes, cfg.cookie_rotation_ns) {
  if (cfg_.accepted.count == 0) cfg_.accepted.add(identity_from_name(kDefaultLocalIdentity, "identity"), "identity");
}

SecureChannel::~SecureChannel() {
  for (auto& o : outstanding_) o.wipe();
  sodium_memzero(cookie_.data(), cookie_.size());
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
  if (previous_.id() == session_id) return Slot::kPrevious;
  if (pending_[0].id() == session_id) return Slot::kPending0;
  if (pending_[1].id() == session_id) return Slot::kPending1;
  return Slot::kNone;
}

const SessionCipher& SecureChannel::cipher(Slot slot) const {
  switch (slot) {
    case Slot::kPrevious:
      return previous_;
    case Slot::kPending0:
      return pending_[0];
    case Slot::kPending1:
      return pending_[1];
    default:
      return live_;
  }
}

void SecureChannel::replace_live(SessionCipher& next, std::uint64_t continues, std::int64_t now_ns) {
  previous_.clear();
  if (continues != 0 && continues == live_.id()) {
    // A re-key: what the peer sent under the old session before it saw the new one still opens.
    previous_.take(live_);
    previous_until_ns_ = now_ns + cfg_.hello_retry_ns;
    ++counters_.rekeys;
  } else {
    live_.clear();  // another process's session (a restart): nothing of it is wanted
    continues = 0;
  }
  live_.take(next);
  live_since_ns_ = now_ns;
  live_continues_ = continues;
}

void SecureChannel::confirm(Slot slot, std::int64_t now_ns) {
  if (slot != Slot::kPending0 && slot != Slot::kPending1) return;
  const std::size_t i = slot == Slot::kPending0 ? 0 : 1;
  replace_live(pending_[i], pending_continues_[i], now_ns);
  for (auto& p : pending_) p.clear();  // the other answered HELLO lost the race
  pending_continues_ = {};
  last_authentic_ns_ = now_ns;
  ++counters_.sessions_confirmed;
}

void SecureChannel::tick(std::int64_t now_ns) {
  if (!secure()) return;
  if (!previous_.empty() && now_ns >= previous_until_ns_) previous_.clear();
  if (live_.empty()) return;
  if (now_ns - live_since_ns_ >= cfg_.reject_after_ns || live_.sealed() >= cfg_.reject_after_messages) {
    live_.clear();
    live_continues_ = 0;
    ++counters_.sessions_expired;
  } else if (role_ == Role::kResponder && cfg_.retire_after_silence_ns > 0 &&
             now_ns - last_authentic_ns_ > cfg_.retire_after_silence_ns) {
    live_.clear();
    live_continues_ = 0;
    ++counters_.sessions_retired;
  }
}

bool SecureChannel::rekey_due(std::int64_t now_ns) const {
  return now_ns - live_since_ns_ >= cfg_.rekey_after_ns || live_.sealed() >= cfg_.rekey_after_messages;
}

std::span<const std::uint8_t> SecureChannel::poll(std::int64_t now_ns) {
  if (!secure() || role_ != Role::kInitiator) return {};
  const bool silent = !live_.empty() && now_ns - last_authentic_ns_ > cfg_.rekey_after_silence_ns;
  if (!live_.empty() && !retry_requested_ && !cookie_requested_ && !silent && !rekey_due(now_ns)) return {};
  // A COOKIE is answered at once (it answers our newest HELLO, once); a RETRY at once within
  // its own rate (the responder is known to be up and to hold no session); otherwise an
  // unanswered HELLO is only resent after hello_retry_ns.
  const std::int64_t wait_ns = cookie_requested_  ? 0
                               : retry_requested_ ? cfg_.retry_interval_ns
                               : awaiting_answer_ ? cfg_.hello_retry_ns
                                                  : 0;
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
  h.rekeys_session = live_.id();
  h.initiator = own_identity_;
  h.responder = peer_identity_;
  h.cookie = cookie_;
  last_hello_timestamp_ns_ = h.timestamp_ns;
  o.hello = build_hello(auth_, h);
  o.hash = hash_of(o.hello);
  o.valid = true;
  have_sent_hello_ = true;
  awaiting_answer_ = true;
  last_hello_ns_ = now_ns;
  retry_requested_ = false;
  cookie_requested_ = false;
  ++counters_.hellos_sent;
  return o.hello;
}

DecodeStatus SecureChannel::on_handshake(std::span<const std::uint8_t> d, const PeerAddress& from, std::int64_t now_ns,
                                         std::span<const std::uint8_t>& reply) {
  reply = {};
  if (!secure() || d.size() < 4) return d.size() < 4 ? DecodeStatus::kTruncated : DecodeStatus::kBadType;
  const std::uint8_t type = d[3];
  if (role_ == Role::kResponder && type == kTypeHello) return on_hello(d, from, now_ns, reply);
  if (role_ == Role::kInitiator && type == kTypeWelcome) return on_welcome(d, now_ns);
  if (role_ == Role::kInitiator && type == kTypeRetry) return on_retry(d);
  if (role_ == Role::kInitiator && type == kTypeCookie) return on_cookie(d);
  return DecodeStatus::kBadType;
}

DecodeStatus SecureChannel::on_hello(std::span<const std::uint8_t> d, const PeerAddress& from, std::int64_t now_ns,
                                     std::span<const std::uint8_t>& reply) {
  Hello h;
  if (auto s = parse_hello(auth_, d, h); s != DecodeStatus::kOk) return s;
  if (h.responder != own_identity_ || !cfg_.accepted.contains(h.initiator)) return DecodeStatus::kWrongIdentity;
  if (h.timestamp_ns <= newest_hello_timestamp_ns_) return DecodeStatus::kHandshakeReplay;
  if (!budgets_.allow_hello(from, now_ns)) return DecodeStatus::kRateLimited;
  if (!cookies_.valid(h.cookie, from, now_ns)) {
    CookieReply c;
    c.hello_hash = hash_of(d);
    c.cookie = cookies_.cookie_for(from, now_ns);
    cookie_reply_ = build_cookie(auth_, c);
    ++counters_.cookies_sent;
    reply = cookie_reply_;
    return DecodeStatus::kCookieRequired;
  }
  if (!gcra_allows(x25519_tat_ns_, now_ns, cfg_.hello_interval_ns, cfg_.hello_burst)) return DecodeStatus::kRateLimited;
  newest_hello_timestamp_ns_ = h.timestamp_ns;
  SecretKey secret{};
  random(secret);
  Welcome w;
  random(w.nonce);
  w.ephemeral = public_key_of(secret);
  w.hello_hash = hash_of(d);
  w.continues_session = h.rekeys_session != 0 && h.rekeys_session == live_.id() ? h.rekeys_session : 0;
  welcome_ = build_welcome(auth_, w);
  SessionKeys keys;
  const bool ok = derive_session_keys(auth_, secret, h.ephemeral, d, welcome_, h.initiator, h.responder, keys);
  sodium_memzero(secret.data(), secret.size());
  if (!ok) return DecodeStatus::kBadKey;
  pending_[pending_next_].assign(keys, Role::kResponder);
  pending_continues_[pending_next_] = w.continues_session;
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
  if (!derive_session_keys(auth_, match->secret, w.ephemeral, match->hello, d, own_identity_, peer_identity_, keys)) {
    match->wipe();
    return DecodeStatus::kBadKey;
  }
  SessionCipher next;
  next.assign(keys, Role::kInitiator);
  replace_live(next, w.continues_session, now_ns);
  for (auto& o : outstanding_) o.wipe();  // forward secrecy: nothing left to recompute the keys from
  last_authentic_ns_ = now_ns;
  retry_requested_ = false;
  cookie_requested_ = false;
  awaiting_answer_ = false;
  ++counters_.welcomes_accepted;
  return DecodeStatus::kOk;
}

DecodeStatus SecureChannel::on_retry(std::span<const std::uint8_t> d) {
  Retry r;
  if (auto s = parse_retry(auth_, d, r); s != DecodeStatus::kOk) return s;
  // Only a RETRY about the session in use now means anything; older ones are replays.
  if (live_.empty() || r.session_id != live_.id()) return DecodeStatus::kHandshakeReplay;
  retry_requested_ = true;
  cookie_ = r.cookie;
  ++counters_.retries_accepted;
  return DecodeStatus::kOk;
}

DecodeStatus SecureChannel::on_cookie(std::span<const std::uint8_t> d) {
  CookieReply c;
  if (auto s = parse_cookie(auth_, d, c); s != DecodeStatus::kOk) return s;
  // Only a COOKIE for the newest HELLO, once: a replayed one answers nothing outstanding.
  Outstanding& newest = outstanding_[0];
  if (!newest.valid || sodium_memcmp(newest.hash.data(), c.hello_hash.data(), newest.hash.size()) != 0)
    return DecodeStatus::kHandshakeReplay;
  newest.wipe();  // the responder did no X25519 for it: no WELCOME will come
  cookie_ = c.cookie;
  cookie_requested_ = true;
  ++counters_.cookies_accepted;
  return DecodeStatus::kOk;
}

std::span<const std::uint8_t> SecureChannel::on_unknown_session(std::uint64_t session_id, const PeerAddress& from,
                                                                std::int64_t now_ns) {
  // With a live session, data of another session is old or foreign: no answer.
  if (!secure() || role_ != Role::kResponder || !live_.empty() || session_id == 0) return {};
  if (!budgets_.allow_retry(from, now_ns)) return {};
  Retry r;
  r.session_id = session_id;
  r.cookie = cookies_.cookie_for(from, now_ns);
  retry_ = build_retry(auth_, r);
  ++counters_.retries_sent;
  return retry_;
}

JsonObject handshake_json(const SecureChannel& channel) {
  const auto& c = channel.counters();
  JsonObject o;
  o.add("mode", channel.secure() ? "psk_x25519_chacha20poly1305" : "insecure")
      .add("identity", identity_name(channel.own_identity()))
      .add("hellos_sent", c.hellos_sent)
      .add("hellos_accepted", c.hellos_accepted)
      .add("welcomes_accepted", c.welcomes_accepted)
      .add("retries_sent", c.retries_sent)
      .add("retries_accepted", c.retries_accepted)
      .add("cookies_sent", c.cookies_sent)
      .add("cookies_accepted", c.cookies_accepted)
      .add("sessions_confirmed", c.sessions_confirmed)
      .add("rekeys", c.rekeys)
      .add("sessions_expired", c.sessions_expired)
      .add("sessions_retired", c.sessions_retired);
  return o;
}

void establish_in_process(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns) {
  if (!initiator.secure() || !responder.secure()) return;
  const PeerAddress in_process{};
  std::span<const std::uint8_t> answer;
  std::span<const std::uint8_t> none;
  // HELLO, COOKIE, HELLO with the cookie, WELCOME.
  for (int round = 0; round < 2 && initiator.live().empty(); ++round) {
    const auto hello = initiator.poll(now_ns);
    const DecodeStatus s = responder.on_handshake(hello, in_process, now_ns, answer);
    if ((s != DecodeStatus::kOk && s != DecodeStatus::kCookieRequired) ||
        initiator.on_handshake(answer, in_process, now_ns, none) != DecodeStatus::kOk) {
      return;
    }
  }
  responder.confirm(responder.find(initiator.live().id()), now_ns);
}

}  // namespace telemanip::protocol
