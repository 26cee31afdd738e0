#pragma once
// --foxglove ADDR:PORT: a live server of the Foxglove WebSocket protocol (foxglove.websocket.v1,
// github.com/foxglove/ws-protocol docs/spec.md), so that Foxglove or Lichtblick connect to a
// running station and see the same channels, with the same jsonschemas and JSON messages, as
// its --record file. It is a ChannelSink of the run's streams (mcap_recording.hpp): the
// recording's own threads hand it each channel and message; its own thread (Boost.Beast, like
// the console's) serves the clients. Nothing of it runs on a 1 kHz loop.
//
// The console's rules: read-only (a client may subscribe and unsubscribe; anything else it
// sends is counted and ignored, and the server offers no capability to publish, call or set);
// loopback only unless the station has a key, and then every client needs the printed token
// (?token=); at most max_clients; a message for a channel nobody subscribed to is not even
// copied; a client whose unsent data exceed client_queue_bytes is dropped.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "telemanip/common/endpoint.hpp"
#include "telemanip/common/event_channel.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/option_table.hpp"

namespace telemanip::console {

struct FoxgloveOptions {
  Endpoint bind;
  std::string token;  // required as ?token= when not empty
  std::string name = "telemanip";
  int max_clients = 16;
  double flush_hz = 50.0;                      // messages go out in batches at this rate
  std::size_t client_queue_bytes = 16u << 20;  // unsent bytes before a client is dropped
};

class FoxgloveServer final : public ChannelSink {
 public:
  // Binds at once (ConfigError with one line when it cannot) and starts its thread.
  explicit FoxgloveServer(FoxgloveOptions options);
  ~FoxgloveServer() override;
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  void add_channel(std::uint16_t id, const std::string& topic, const std::string& schema_name,
                   std::string_view jsonschema) override;
  void message(std::uint16_t id, std::uint64_t log_time_ns, std::string_view json) override;

  std::uint16_t port() const;
  std::string url() const;  // ws://ADDR:PORT/ with the token: what a viewer connects to
  JsonObject summary() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

struct FoxgloveCli {
  std::string bind;  // empty: off
  int max_clients = 16;
};
void add_foxglove_options(OptionTable& table, FoxgloveCli& cli);
// nullopt without --foxglove; the console's rule for the bind and the token (console_options.hpp).
std::optional<FoxgloveOptions> finish_foxglove_options(const FoxgloveCli& cli, const unsigned char* key,
                                                       std::size_t key_size, const std::string& name);
// The server the options name (nullptr without), its URL logged.
std::unique_ptr<FoxgloveServer> open_foxglove(const std::optional<FoxgloveOptions>& options);

}  // namespace telemanip::console
