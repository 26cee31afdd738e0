#include "telemanip/protocol/codec.hpp"

#include <cmath>

#include "telemanip/protocol/byte_io.hpp"

namespace telemanip::protocol {
namespace {

void write_header(ByteWriter& w, std::uint8_t type, const Header& h) {
  w.u8(kMagic0);
  w.u8(kMagic1);
  w.u8(kWireVersion);
  w.u8(type);
  w.u64(h.session_id);
  w.u64(h.sequence);
  w.i64(h.send_time_ns);
}

Header read_header(ByteReader& r) {
  Header h;
  h.session_id = r.u64();
  h.sequence = r.u64();
  h.send_time_ns = r.i64();
  return h;
}

bool all_finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

std::size_t expected_size(std::uint8_t type) {
  return type == kTypeCommand ? kCommandDatagramSize : kFeedbackDatagramSize;
}

}  // namespace

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kTruncated:
      return "truncated";
    case DecodeStatus::kOversized:
      return "oversized";
    case DecodeStatus::kBadMagic:
      return "bad_magic";
    case DecodeStatus::kBadVersion:
      return "bad_version";
    case DecodeStatus::kBadType:
      return "bad_type";
    case DecodeStatus::kBadLength:
      return "bad_length";
    case DecodeStatus::kBadMac:
      return "bad_mac";
    case DecodeStatus::kNonFinite:
      return "non_finite";
    case DecodeStatus::kOutOfRange:
      return "out_of_range";
    case DecodeStatus::kReplay:
      return "replay";
    case DecodeStatus::kRetiredSession:
      return "retired_session";
    case DecodeStatus::kStaleSession:
      return "stale_session";
    case DecodeStatus::kUnknownSession:
      return "unknown_session";
    case DecodeStatus::kHandshakeReplay:
      return "handshake_replay";
    case DecodeStatus::kRateLimited:
      return "rate_limited";
    case DecodeStatus::kBadKey:
      return "bad_key";
    case DecodeStatus::kTooLate:
      return "too_late";
    case DecodeStatus::kWrongIdentity:
      return "wrong_identity";
    case DecodeStatus::kCookieRequired:
      return "cookie_required";
    case DecodeStatus::kCount:
      break;
  }
  return "unknown";
}

std::size_t encode(const CommandMsg& msg, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  write_header(w, kTypeCommand, msg.header);
  w.f64(msg.gamma_l_rad);
  w.f64(msg.q_l_rad);
  w.f64(msg.port_value);
  w.u8(static_cast<std::uint8_t>(msg.port));
  w.u8(msg.flags);
  return kCommandDatagramSize;
}

std::size_t encode(const FeedbackMsg& msg, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  write_header(w, kTypeFeedback, msg.header);
  w.f64(msg.gamma_r_rad);
  w.u8(msg.b);
  w.u8(static_cast<std::uint8_t>(msg.grasp_state));
  w.u16(msg.flags);
  w.f64(msg.f_k_n);
  w.f64(msg.beta1_rad);
  w.f64(msg.beta2_rad);
  w.f64(msg.alpha_rad);
  w.f64(msg.d_k_mm);
  w.u64(msg.echo_sequence);
  w.i64(msg.echo_send_time_ns);
  w.i64(msg.echo_hold_ns);
  w.f64(msg.port_value);
  return kFeedbackDatagramSize;
}

DecodeStatus check_frame(std::span<const std::uint8_t> d, std::uint8_t expected_type) {
  if (d.size() > kMaxDatagramSize) return DecodeStatus::kOversized;
  if (d.size() < kHeaderSize + kTagSize) return DecodeStatus::kTruncated;
  if (d[0] != kMagic0 || d[1] != kMagic1) return DecodeStatus::kBadMagic;
  if (d[2] != kWireVersion) return DecodeStatus::kBadVersion;
  if (d[3] != expected_type) return DecodeStatus::kBadType;
  if (d.size() != expected_size(expected_type)) {
    return d.size() < expected_size(expected_type) ? DecodeStatus::kTruncated : DecodeStatus::kBadLength;
  }
  return DecodeStatus::kOk;
}

DecodeStatus decode(std::span<const std::uint8_t> d, CommandMsg& out) {
  if (auto s = check_frame(d, kTypeCommand); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  CommandMsg m;
  m.header = read_header(r);
  m.gamma_l_rad = r.f64();
  m.q_l_rad = r.f64();
  m.port_value = r.f64();
  const std::uint8_t port = r.u8();
  m.flags = r.u8();
  if (!all_finite({m.gamma_l_rad, m.q_l_rad, m.port_value})) return DecodeStatus::kNonFinite;
  if (port >= static_cast<std::uint8_t>(PortKind::kCount)) return DecodeStatus::kOutOfRange;
  if ((m.flags & ~kCommandFlagsDefined) != 0) return DecodeStatus::kOutOfRange;
  m.port = static_cast<PortKind>(port);
  out = m;
  return DecodeStatus::kOk;
}

DecodeStatus decode(std::span<const std::uint8_t> d, FeedbackMsg& out) {
  if (auto s = check_frame(d, kTypeFeedback); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  FeedbackMsg m;
  m.header = read_header(r);
  m.gamma_r_rad = r.f64();
  m.b = r.u8();
  const std::uint8_t state = r.u8();
  m.flags = r.u16();
  m.f_k_n = r.f64();
  m.beta1_rad = r.f64();
  m.beta2_rad = r.f64();
  m.alpha_rad = r.f64();
  m.d_k_mm = r.f64();
  m.echo_sequence = r.u64();
  m.echo_send_time_ns = r.i64();
  m.echo_hold_ns = r.i64();
  m.port_value = r.f64();
  if (!all_finite({m.gamma_r_rad, m.f_k_n, m.beta1_rad, m.beta2_rad, m.alpha_rad, m.d_k_mm, m.port_value})) {
    return DecodeStatus::kNonFinite;
  }
  if (m.b > 1 || state >= static_cast<std::uint8_t>(GraspState::kCount) || m.echo_hold_ns < 0) {
    return DecodeStatus::kOutOfRange;
  }
  m.grasp_state = static_cast<GraspState>(state);
  out = m;
  return DecodeStatus::kOk;
}

}  // namespace telemanip::protocol
