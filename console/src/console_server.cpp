#include "telemanip/console/console_server.hpp"

#include <sodium.h>

#include <map>
#include <utility>  // Boost 1.74 asio uses std::exchange without including it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <list>
#include <optional>
#include <sstream>
#include <thread>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/data_dir.hpp"
#include "telemanip/common/realtime.hpp"
#include "web_util.hpp"

#ifndef TELEMANIP_CONSOLE_DIR
#define TELEMANIP_CONSOLE_DIR "console/web"
#endif

namespace telemanip::console {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kConsoleMessageLimit_bytes = 4096;  // one WebSocket message from a client
constexpr auto kHttpTimeout = std::chrono::seconds(10);

const char* content_type(const std::string& path) {
  if (path.ends_with(".html")) return "text/html; charset=utf-8";
  if (path.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (path.ends_with(".css")) return "text/css; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

class WsSession;

struct ConsoleServer::Impl {
  ConsoleOptions options;
  std::string hello;
  FrameBuilder frame;
  ConsoleCounters counters;
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  asio::steady_timer frame_timer{io};
  std::list<std::weak_ptr<WsSession>> sessions;  // touched on the console thread only
  std::atomic<int> live_clients{0};
  std::thread thread;
  std::uint16_t port = 0;
  std::map<std::string, std::string> files;  // path -> content, read once at start

  void accept();
  void schedule_frame(Clock::time_point due);
  void broadcast();
};

// One WebSocket client. Owns its stream; keeps at most one frame in flight and one waiting.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, ConsoleServer::Impl& server) : ws_(std::move(socket)), server_(server) {}

  void start(http::request<http::empty_body> request) {
    ws_.read_message_max(kConsoleMessageLimit_bytes);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  // A new frame is due. Sends it now, or keeps it as the one waiting (replacing an older one),
  // or drops this client when its last frame has been stuck for too long.
  void offer(const std::shared_ptr<const std::string>& frame, Clock::time_point now) {
    if (!open_) return;
    if (!writing_) return write(frame, now);
    if (now - write_started_ > std::chrono::duration<double>(server_.options.slow_client_timeout_s)) {
      ++server_.counters.slow_clients_dropped;
      open_ = false;
      beast::get_lowest_layer(ws_).close();  // cancels the pending write; the handlers end the session
      return;
    }
    if (waiting_) ++server_.counters.frames_skipped;
    waiting_ = frame;
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return finish(ec);
    open_ = true;
    ++server_.counters.ws_accepted;
    write(std::make_shared<const std::string>(server_.hello), Clock::now());
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->finish(ec);
      self->in_.consume(self->in_.size());  // read-only console: what a client says is discarded
      self->read();
    });
  }

  void write(std::shared_ptr<const std::string> frame, Clock::time_point now) {
    writing_ = true;
    write_started_ = now;
    in_flight_ = std::move(frame);
    ws_.text(true);
    ws_.async_write(asio::buffer(*in_flight_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->finish(ec);
      ++self->server_.counters.frames_sent;
      if (self->waiting_ && self->open_) {
        auto next = std::move(self->waiting_);
        self->waiting_.reset();
        self->write(std::move(next), Clock::now());
      }
    });
  }

  void finish(beast::error_code ec) {
    if (ended_) return;
    ended_ = true;
    open_ = false;
    if (is_protocol_error(ec) || ec == websocket::error::message_too_big) ++server_.counters.ws_bad_frames;
    ++server_.counters.ws_closed;
    if (accepted()) --server_.live_clients;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

  bool accepted() const { return counted_; }

  websocket::stream<beast::tcp_stream> ws_;
  ConsoleServer::Impl& server_;
  beast::flat_buffer in_;
  std::shared_ptr<const std::string> in_flight_, waiting_;
  Clock::time_point write_started_{};
  bool writing_ = false, open_ = false, ended_ = false;

 public:
  bool counted_ = false;  // holds one of the max_clients places
};

// One HTTP connection: serves files, or upgrades to a WebSocket session.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, ConsoleServer::Impl& server) : stream_(std::move(socket)), server_(server) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(kHttpHeaderLimit_bytes);
    parser_->body_limit(0);  // GET only: any body is too large
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted || ec == beast::error::timeout) {
      return close();
    }
    if (ec == http::error::header_limit || ec == http::error::body_limit) {
      ++server_.counters.oversized_http;
      return reply(ec == http::error::header_limit ? http::status::request_header_fields_too_large
                                                   : http::status::payload_too_large,
                   "request too large\n", "text/plain", false);
    }
    if (ec) {
      ++server_.counters.bad_http;
      return close();
    }
    ++server_.counters.http_requests;
    auto request = parser_->release();
    const beast::string_view target = request.target();
    const std::string path(target.substr(0, target.find('?')));
    if (!server_.options.token.empty()) {
      const auto token = query_value(target, "token");
      if (!token || !equal_in_constant_time(*token, server_.options.token)) {
        ++server_.counters.unauthorized;
        return reply(http::status::unauthorized, "open the URL the station printed (it carries the token)\n",
                     "text/plain", false);
      }
    }
    if (request.method() != http::verb::get) {
      ++server_.counters.bad_http;
      return reply(http::status::method_not_allowed, "read-only console: GET only\n", "text/plain", false);
    }
    if (path == "/ws") {
      if (!websocket::is_upgrade(request))
        return reply(http::status::bad_request, "WebSocket only\n", "text/plain", false);
      if (server_.live_clients.load() >= server_.options.max_clients) {
        ++server_.counters.ws_refused_full;
        return reply(http::status::service_unavailable, "too many console clients\n", "text/plain", false);
      }
      ++server_.live_clients;
      auto session = std::make_shared<WsSession>(stream_.release_socket(), server_);
      session->counted_ = true;
      server_.sessions.push_back(session);
      session->start(std::move(request));
      return;
    }
    const auto file = server_.files.find(path == "/" ? "/index.html" : path);
    if (file == server_.files.end()) {
      ++server_.counters.not_found;
      return reply(http::status::not_found, "not found\n", "text/plain", request.keep_alive());
    }
    ++server_.counters.files_served;
    reply(http::status::ok, file->second, content_type(file->first), request.keep_alive());
  }

  void reply(http::status status, const std::string& body, const char* type, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "telemanip-console");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(keep_alive);
    res->body() = body;
    res->prepare_payload();
    http::async_write(stream_, *res, [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
      if (ec || !keep_alive) return self->close();
      self->read();
    });
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.socket().close(ignored);
  }

  beast::tcp_stream stream_;
  ConsoleServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
};

void ConsoleServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) std::make_shared<HttpSession>(std::move(socket), *this)->read();
    accept();
  });
}

void ConsoleServer::Impl::schedule_frame(Clock::time_point due) {
  frame_timer.expires_at(due);
  frame_timer.async_wait([this, due](beast::error_code ec) {
    if (ec) return;
    broadcast();
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.frame_rate_hz));
    auto next = due + period;
    if (next < Clock::now()) next = Clock::now() + period;  // after a stall: no burst
    schedule_frame(next);
  });
}

void ConsoleServer::Impl::broadcast() {
  sessions.remove_if([](const std::weak_ptr<WsSession>& s) { return s.expired(); });
  if (sessions.empty()) return;  // nobody watching: no frame built
  const auto text = std::make_shared<const std::string>(frame());
  const auto now = Clock::now();
  for (auto& weak : sessions) {
    if (auto s = weak.lock()) s->offer(text, now);
  }
}

ConsoleServer::ConsoleServer(ConsoleOptions options, std::string hello, FrameBuilder frame)
    : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  I.options = std::move(options);
  I.hello = std::move(hello);
  I.frame = std::move(frame);
  if (!(I.options.frame_rate_hz > 0 && I.options.frame_rate_hz <= 240))
    throw ConfigError("--console-rate-hz must be in (0, 240]");
  if (I.options.max_clients < 1) throw ConfigError("--console-max-clients must be >= 1");
  for (const char* name : {"index.html", "console.js", "console.css"}) {
    std::ifstream f(std::filesystem::path(I.options.web_root) / name, std::ios::binary);
    if (!f) throw ConfigError("console: cannot read " + I.options.web_root + "/" + name + " (TELEMANIP_CONSOLE_DIR)");
    std::ostringstream content;
    content << f.rdbuf();
    I.files[std::string("/") + name] = content.str();
  }
  open_listener(I.acceptor, I.options.bind, "--console");
  I.port = I.acceptor.local_endpoint().port();
  I.accept();
  I.schedule_frame(Clock::now());
  I.thread = std::thread([&I] {
    // Never the loop's real-time priority, and below the loops when they are SCHED_OTHER: the
    // console is a view, it waits for the control.
    run_as_background_thread(10);
    I.io.run();
  });
}

ConsoleServer::~ConsoleServer() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::uint16_t ConsoleServer::port() const {
  return impl_->port;
}

std::string ConsoleServer::url() const {
  return viewer_url("http", impl_->options.bind.address, impl_->port, impl_->options.token);
}

const ConsoleCounters& ConsoleServer::counters() const {
  return impl_->counters;
}
int ConsoleServer::clients() const {
  return impl_->live_clients.load();
}

JsonObject ConsoleServer::summary() const {
  const auto& c = impl_->counters;
  return JsonObject()
      .add("port", static_cast<std::int64_t>(impl_->port))
      .add("http_requests", c.http_requests.load())
      .add("files_served", c.files_served.load())
      .add("not_found", c.not_found.load())
      .add("unauthorized", c.unauthorized.load())
      .add("bad_http", c.bad_http.load())
      .add("oversized_http", c.oversized_http.load())
      .add("ws_accepted", c.ws_accepted.load())
      .add("ws_refused_full", c.ws_refused_full.load())
      .add("ws_bad_frames", c.ws_bad_frames.load())
      .add("ws_closed", c.ws_closed.load())
      .add("slow_clients_dropped", c.slow_clients_dropped.load())
      .add("frames_sent", c.frames_sent.load())
      .add("frames_skipped", c.frames_skipped.load());
}

std::string console_token(const unsigned char* key, std::size_t key_size) {
  static constexpr char kLabel[] = "telemanip console token v1";
  unsigned char out[16];
  crypto_generichash(out, sizeof out, reinterpret_cast<const unsigned char*>(kLabel), sizeof kLabel - 1, key, key_size);
  char hex[2 * sizeof out + 1];
  sodium_bin2hex(hex, sizeof hex, out, sizeof out);
  return hex;
}

std::string console_web_dir() {
  return shipped_data_dir("TELEMANIP_CONSOLE_DIR", "console", TELEMANIP_CONSOLE_DIR);
}

bool is_loopback_address(const std::string& address) {
  if (address == "localhost") return true;
  beast::error_code ec;
  const auto a = asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

}  // namespace telemanip::console
