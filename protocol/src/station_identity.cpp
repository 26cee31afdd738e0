#include "telemanip/protocol/station_identity.hpp"

#include <algorithm>

#include "telemanip/common/config_error.hpp"

namespace telemanip::protocol {

namespace {
bool allowed(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
}
}  // namespace

Identity identity_from_name(std::string_view name, std::string_view what) {
  if (name.empty() || name.size() > kIdentitySize || !std::all_of(name.begin(), name.end(), allowed)) {
    throw ConfigError(std::string(what) + " must be 1-32 characters of A-Z a-z 0-9 . _ -, got '" + std::string(name) +
                      "'");
  }
  Identity id{};
  std::copy(name.begin(), name.end(), id.begin());
  return id;
}

std::string identity_name(const Identity& id) {
  const auto end = std::find(id.begin(), id.end(), std::uint8_t{0});
  return std::string(id.begin(), end);
}

void AcceptedIdentities::add(const Identity& id, std::string_view what) {
  if (contains(id)) return;
  if (count == kMaxAcceptedIdentities) {
    throw ConfigError(std::string(what) + ": at most " + std::to_string(kMaxAcceptedIdentities) + " identities");
  }
  ids[count++] = id;
}

bool AcceptedIdentities::contains(const Identity& id) const {
  return std::find(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(count), id) !=
         ids.begin() + static_cast<std::ptrdiff_t>(count);
}

}  // namespace telemanip::protocol
