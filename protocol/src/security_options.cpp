#include "telemanip/protocol/security_options.hpp"

#include <algorithm>
#include <cstdio>
#include <string_view>

#include "telemanip/common/config_error.hpp"

namespace telemanip::protocol {

void add_security_options(OptionTable& t, SecurityOptions& o, Role role) {
  t.group("security");
  t.text("--key-file", o.key_file, "FILE", "pre-shared 32-byte key (hex) authenticating every datagram");
  t.flag("--insecure", o.insecure, "run WITHOUT authentication: anyone who can reach the port can command it");
  t.text("--keygen", o.keygen_file, "FILE", "write a new random key to FILE (mode 0600) and exit");
  const bool initiator = role == Role::kInitiator;
  t.text("--identity", o.identity, "NAME",
         initiator ? "this station's name in the handshake, 1-32 of A-Z a-z 0-9 . _ - (default local)"
                   : "this station's name in the handshake, 1-32 of A-Z a-z 0-9 . _ - (default remote)");
  if (initiator) {
    t.text("--remote-identity", o.peer_identities, "NAME",
           "the remote station's --identity: a remote of another name refuses this station (default remote)");
  } else {
    t.text("--accept-identities", o.peer_identities, "NAME[,NAME]",
           "the local stations' --identity values this station answers, up to 16 (default local)");
  }
  t.number("--rekey-after", o.rekey_after_s, "s", Range::closed(1, 86400),
           initiator ? "handshake a new session after this long (the old one carries on until it is live); a "
                       "session ends at 1.5 x this"
                     : "a session ends at 1.5 x this (set it as on the local station, which re-keys)");
}

HandshakeConfig handshake_config(const SecurityOptions& o, Role role) {
  HandshakeConfig c;
  const bool initiator = role == Role::kInitiator;
  if (!o.identity.empty()) c.own_identity = identity_from_name(o.identity, "--identity");
  if (initiator && !o.peer_identities.empty()) {
    c.peer_identity = identity_from_name(o.peer_identities, "--remote-identity");
  }
  if (!initiator) {
    std::size_t start = 0;
    while (start <= o.peer_identities.size() && !o.peer_identities.empty()) {
      const std::size_t comma = std::min(o.peer_identities.find(',', start), o.peer_identities.size());
      c.accepted.add(
          identity_from_name(std::string_view(o.peer_identities).substr(start, comma - start), "--accept-identities"),
          "--accept-identities");
      start = comma + 1;
    }
  }
  c.rekey_after_ns = static_cast<std::int64_t>(o.rekey_after_s * 1e9);
  c.reject_after_ns = static_cast<std::int64_t>(1.5 * o.rekey_after_s * 1e9);
  return c;
}

bool run_keygen_if_asked(const SecurityOptions& o) {
  if (o.keygen_file.empty()) return false;
  write_new_key_file(o.keygen_file);
  std::printf("wrote new key to %s (mode 0600); copy it to the other station once\n", o.keygen_file.c_str());
  return true;
}

std::optional<Key> resolve_key(const SecurityOptions& o, const std::string& program) {
  if (o.insecure && !o.key_file.empty()) throw ConfigError("give either --key-file or --insecure, not both");
  if (o.insecure) {
    std::fprintf(stderr,
                 "%s: WARNING: --insecure: datagrams are NOT authenticated; any host that reaches this port "
                 "can drive the system\n",
                 program.c_str());
    return std::nullopt;
  }
  if (o.key_file.empty()) throw ConfigError("no key: give --key-file FILE (make one with --keygen FILE) or --insecure");
  return load_key_file(o.key_file);
}

}  // namespace telemanip::protocol
