#pragma once
// What the console's and the Foxglove server's HTTP and WebSocket handling share: the token in
// the query string, compared in constant time, and which errors are a client's bad frames.
#include <sodium.h>

#include <cstdint>
#include <optional>
#include <sstream>
#include <string>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/endpoint.hpp"

namespace telemanip::console {

// Bytes of one HTTP request's header either server reads before it refuses the request.
constexpr std::size_t kHttpHeaderLimit_bytes = 8 * 1024;

// The value of name=... in a query string, or nullopt.
inline std::optional<std::string> query_value(boost::beast::string_view target, const std::string& name) {
  const auto q = target.find('?');
  if (q == boost::beast::string_view::npos) return std::nullopt;
  std::string query(target.substr(q + 1));
  std::istringstream in(query);
  std::string item;
  while (std::getline(in, item, '&')) {
    if (item.rfind(name + "=", 0) == 0) return item.substr(name.size() + 1);
  }
  return std::nullopt;
}

inline bool equal_in_constant_time(const std::string& a, const std::string& b) {
  return a.size() == b.size() && sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

// A WebSocket error that means the client broke the protocol (not an orderly close).
inline bool is_protocol_error(const boost::beast::error_code& ec) {
  namespace websocket = boost::beast::websocket;
  return ec.category() == websocket::make_error_code(websocket::error::closed).category() &&
         ec != websocket::error::closed;
}

// scheme://ADDR:PORT/ (an IPv6 address in brackets), with ?token= when there is one.
inline std::string viewer_url(const std::string& scheme, const std::string& address, std::uint16_t port,
                              const std::string& token) {
  const std::string host = address.find(':') != std::string::npos ? "[" + address + "]" : address;
  std::string url = scheme + "://" + host + ":" + std::to_string(port) + "/";
  if (!token.empty()) url += "?token=" + token;
  return url;
}

// Binds and listens on bind ("localhost" is 127.0.0.1); ConfigError naming the option otherwise.
inline void open_listener(boost::asio::ip::tcp::acceptor& acceptor, const Endpoint& bind, const std::string& option) {
  namespace asio = boost::asio;
  boost::beast::error_code ec;
  const auto address = asio::ip::make_address(bind.address == "localhost" ? "127.0.0.1" : bind.address, ec);
  if (ec) throw ConfigError(option + " " + bind.to_string() + ": not an IP address");
  const asio::ip::tcp::endpoint ep(address, bind.port);
  acceptor.open(ep.protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(ep, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw ConfigError(option + " " + bind.to_string() + ": " + ec.message());
}

}  // namespace telemanip::console
