#pragma once
// --key-file / --insecure / --keygen, the same on every program, and the handshake's
// identities and session lifetime (--identity, --remote-identity or --accept-identities,
// --rekey-after), which differ by role.
#include <optional>
#include <string>

#include "telemanip/common/option_table.hpp"

#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/secure_channel.hpp"

namespace telemanip::protocol {

struct SecurityOptions {
  std::string key_file;
  bool insecure = false;
  std::string keygen_file;
  std::string identity;          // empty: the role's default name
  std::string peer_identities;   // initiator: the remote's name; responder: accepted names, comma-separated
  double rekey_after_s = 120.0;  // WireGuard's REKEY_AFTER_TIME; sessions end at 1.5 x this
};

void add_security_options(OptionTable& table, SecurityOptions& opts, Role role);

// The handshake's identities and lifetimes from the options; throws ConfigError (one line) for
// a bad name. The caller sets the retry and silence intervals, which depend on the delays.
HandshakeConfig handshake_config(const SecurityOptions& opts, Role role);

// With --keygen FILE: writes the key, says so and returns true (the program then exits 0).
bool run_keygen_if_asked(const SecurityOptions& opts);

// Loads the key, or returns nullopt for --insecure (after printing a loud warning).
// Throws ConfigError when neither or both are given, or the key file is bad.
std::optional<Key> resolve_key(const SecurityOptions& opts, const std::string& program);

}  // namespace telemanip::protocol
