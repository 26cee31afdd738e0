#pragma once
// The operator console's server: plain HTTP for the static page (GET /, /console.js,
// /console.css) and a WebSocket at /ws that streams JSON frames, in its own thread with its own
// io_context (Boost.Beast). It never touches the loop: the frame builder it is given reads the
// station's lock-free Snapshot, on the console thread, at the frame rate.
//
// Read-only by construction: what a client sends on the WebSocket is read only to notice a
// close or a malformed frame, and is otherwise discarded; no request changes the station.
//
// Bounded: at most max_clients WebSockets; a client whose previous frame is still unsent when
// the next is due gets only the newest one (frames are skipped, never queued), and a client
// that has not taken a frame for slow_client_timeout_s is dropped. HTTP requests over 8 KiB of
// header, or with a body, are answered 431 / 413 and closed; malformed requests and malformed
// WebSocket frames are closed (Beast sends the WebSocket close frame) and counted.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "telemanip/common/endpoint.hpp"
#include "telemanip/common/json_writer.hpp"

namespace telemanip::console {

struct ConsoleOptions {
  Endpoint bind;                       // --console ADDR:PORT (port 0: any free port)
  std::string token;                   // required as ?token= on every request; empty: none needed
  std::string web_root;                // folder holding index.html, console.js, console.css
  int max_clients = 32;                // WebSockets at once
  double frame_rate_hz = 30.0;         // frames per second to every client
  double slow_client_timeout_s = 1.0;  // a frame unsent for longer drops the client
};

struct ConsoleCounters {
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> files_served{0};
  std::atomic<std::uint64_t> not_found{0};
  std::atomic<std::uint64_t> unauthorized{0};    // missing or wrong token
  std::atomic<std::uint64_t> bad_http{0};        // malformed request, closed
  std::atomic<std::uint64_t> oversized_http{0};  // header or body over the limit, 431/413 then closed
  std::atomic<std::uint64_t> ws_accepted{0};
  std::atomic<std::uint64_t> ws_refused_full{0};  // max_clients reached: 503
  std::atomic<std::uint64_t> ws_bad_frames{0};    // malformed WebSocket frames, closed by Beast
  std::atomic<std::uint64_t> ws_closed{0};        // every WebSocket that ended, for any reason
  std::atomic<std::uint64_t> slow_clients_dropped{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_skipped{0};  // a newer frame replaced an unsent one
};

// Builds one frame (a JSON text) from the station's snapshot; called on the console thread.
using FrameBuilder = std::function<std::string()>;

class ConsoleServer {
 public:
  // Binds at once (throws ConfigError with one line when it cannot) and starts the thread.
  // hello is sent to every client when it connects (what does not change during the run).
  ConsoleServer(ConsoleOptions options, std::string hello, FrameBuilder frame);
  ~ConsoleServer();
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  std::uint16_t port() const;
  // http://ADDR:PORT/ with the token, what the program prints for the user to open.
  std::string url() const;
  const ConsoleCounters& counters() const;
  int clients() const;
  // The "console" block of the station's summary.
  JsonObject summary() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The page's token: BLAKE2b-128 of a fixed label keyed with the PSK, in hex. Knowing it lets a
// browser read the console, never talk to the robot; it reveals nothing of the key.
std::string console_token(const unsigned char* key, std::size_t key_size);

// The folder of the static pages: TELEMANIP_CONSOLE_DIR, else <prefix>/share/telemanip/console
// beside an installed program, else the source folder of a build tree.
std::string console_web_dir();

// true for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(const std::string& address);

}  // namespace telemanip::console
