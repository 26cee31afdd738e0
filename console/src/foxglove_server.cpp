#include "telemanip/console/foxglove_server.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <deque>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>  // Boost 1.74 asio uses std::exchange without including it
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/realtime.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/console/console_server.hpp"
#include "web_util.hpp"

namespace telemanip::console {
// One advertised topic. Outside the anonymous namespace: Impl, a member of the exported class,
// holds them (GCC's -Wsubobject-linkage, where the file is compiled as part of a unity batch).
struct FoxgloveChannel {
  std::uint16_t id;
  std::string topic, schema_name, schema;
};

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

constexpr char kSubprotocol[] = "foxglove.websocket.v1";
constexpr std::size_t kFoxgloveMessageLimit_bytes = 64 * 1024;  // one WebSocket message from a client

// One binary Message Data frame: opcode 0x01, u32 subscription id, u64 timestamp, payload.
std::string message_frame(std::uint32_t subscription, std::uint64_t t_ns, std::string_view payload) {
  std::string f(1 + 4 + 8 + payload.size(), '\0');
  f[0] = 0x01;
  for (int i = 0; i < 4; ++i) f[1 + static_cast<std::size_t>(i)] = static_cast<char>(subscription >> (8 * i));
  for (int i = 0; i < 8; ++i) f[5 + static_cast<std::size_t>(i)] = static_cast<char>(t_ns >> (8 * i));
  std::memcpy(f.data() + 13, payload.data(), payload.size());
  return f;
}

json advertise(const std::vector<FoxgloveChannel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "json"},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", "jsonschema"}});
  return {{"op", "advertise"}, {"channels", list}};
}

}  // namespace

class FoxgloveSession;

struct FoxgloveServer::Impl {
  FoxgloveOptions options;
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  asio::steady_timer flush_timer{io};
  std::thread thread;
  std::uint16_t port = 0;
  std::list<std::weak_ptr<FoxgloveSession>> sessions;  // the server's thread only
  std::atomic<int> live_clients{0};

  // Shared with the recording's threads.
  std::mutex mutex;
  std::vector<FoxgloveChannel> channels;
  struct Pending {
    std::uint16_t channel;
    std::uint64_t t_ns;
    std::string json;
  };
  std::vector<Pending> pending;
  std::vector<std::atomic<int>> subscribers = std::vector<std::atomic<int>>(1024);  // per channel id

  std::atomic<std::uint64_t> accepted{0}, refused_full{0}, unauthorized{0}, bad_requests{0}, slow_dropped{0},
      messages_sent{0}, ignored_client_messages{0};

  void accept();
  void schedule_flush();
  void flush();
  std::string server_info() const;
};

class FoxgloveSession : public std::enable_shared_from_this<FoxgloveSession> {
 public:
  FoxgloveSession(tcp::socket socket, FoxgloveServer::Impl& server) : ws_(std::move(socket)), server_(server) {}

  void start(http::request<http::empty_body> request) {
    ws_.read_message_max(kFoxgloveMessageLimit_bytes);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::sec_websocket_protocol, kSubprotocol); }));
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void send_text(std::string text) { queue(std::move(text), false); }

  // A batch of messages: the ones this client subscribed to, framed with its subscription ids.
  void offer(const std::vector<FoxgloveServer::Impl::Pending>& batch) {
    if (!open_) return;
    for (const auto& m : batch) {
      const auto it = subscription_of_.find(m.channel);
      if (it == subscription_of_.end()) continue;
      queue(message_frame(it->second, m.t_ns, m.json), true);
      ++server_.messages_sent;
      if (!open_) return;
    }
  }

  void advertise_channels(const std::vector<FoxgloveChannel>& channels) {
    if (open_) send_text(advertise(channels).dump());
  }

  ~FoxgloveSession() { unsubscribe_all(); }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return finish();
    open_ = true;
    ++server_.accepted;
    send_text(server_.server_info());
    std::vector<FoxgloveChannel> channels;
    {
      const std::lock_guard<std::mutex> lock(server_.mutex);
      channels = server_.channels;
    }
    if (!channels.empty()) advertise_channels(channels);
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->finish();
      self->on_client_message(beast::buffers_to_string(self->in_.data()), self->ws_.got_text());
      self->in_.consume(self->in_.size());
      self->read();
    });
  }

  // subscribe and unsubscribe; nothing else is served (read-only).
  void on_client_message(const std::string& text, bool is_text) {
    const json j = is_text ? json::parse(text, nullptr, false) : json();
    const std::string op = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned())
          continue;
        const auto requested = s["channelId"].get<std::uint64_t>();
        if (requested == 0 || requested >= server_.subscribers.size()) continue;
        const auto channel = static_cast<std::uint16_t>(requested);
        if (subscription_of_.count(channel)) continue;
        const auto id = static_cast<std::uint32_t>(s["id"].get<std::uint64_t>());
        subscription_of_[channel] = id;
        ++server_.subscribers[channel];
      }
      return;
    }
    if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const auto& id : j["subscriptionIds"]) {
        if (!id.is_number_unsigned()) continue;
        for (auto it = subscription_of_.begin(); it != subscription_of_.end(); ++it) {
          if (it->second != id.get<std::uint64_t>()) continue;
          --server_.subscribers[it->first];
          subscription_of_.erase(it);
          break;
        }
      }
      return;
    }
    ++server_.ignored_client_messages;
  }

  void queue(std::string frame, bool binary) {
    queued_bytes_ += frame.size();
    out_.push_back({std::move(frame), binary});
    if (queued_bytes_ > server_.options.client_queue_bytes) {
      ++server_.slow_dropped;
      out_.clear();
      queued_bytes_ = 0;
      open_ = false;
      beast::get_lowest_layer(ws_).close();  // cancels what is pending; the handlers end the session
      return;
    }
    if (!writing_) write_next();
  }

  void write_next() {
    if (out_.empty() || !open_) return;
    writing_ = true;
    ws_.binary(out_.front().binary);
    ws_.async_write(asio::buffer(out_.front().bytes), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->writing_ = false;
      if (ec) return self->finish();
      self->queued_bytes_ -= std::min(self->queued_bytes_, n);
      self->out_.pop_front();
      self->write_next();
    });
  }

  void unsubscribe_all() {
    for (const auto& [channel, id] : subscription_of_) --server_.subscribers[channel];
    subscription_of_.clear();
  }

  void finish() {
    if (ended_) return;
    ended_ = true;
    open_ = false;
    unsubscribe_all();
    if (counted_) --server_.live_clients;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

  struct Out {
    std::string bytes;
    bool binary;
  };
  websocket::stream<beast::tcp_stream> ws_;
  FoxgloveServer::Impl& server_;
  beast::flat_buffer in_;
  std::deque<Out> out_;
  std::size_t queued_bytes_ = 0;
  std::map<std::uint16_t, std::uint32_t> subscription_of_;  // channel -> the client's subscription id
  bool writing_ = false, open_ = false, ended_ = false;

 public:
  bool counted_ = false;
};

// One HTTP request: the WebSocket upgrade (token, subprotocol, room) or a refusal.
class FoxgloveHandshake : public std::enable_shared_from_this<FoxgloveHandshake> {
 public:
  FoxgloveHandshake(tcp::socket socket, FoxgloveServer::Impl& server) : stream_(std::move(socket)), server_(server) {}
  void read() {
    parser_.header_limit(kHttpHeaderLimit_bytes);
    parser_.body_limit(0);
    stream_.expires_after(std::chrono::seconds(10));
    http::async_read(stream_, buffer_, parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec) {
      ++server_.bad_requests;
      return;
    }
    auto request = parser_.release();
    if (!server_.options.token.empty()) {
      const auto token = query_value(request.target(), "token");
      if (!token || !equal_in_constant_time(*token, server_.options.token)) {
        ++server_.unauthorized;
        return reply(http::status::unauthorized, "connect with the URL the station printed (it carries the token)\n");
      }
    }
    const auto offered = request[http::field::sec_websocket_protocol];
    if (!websocket::is_upgrade(request) || offered.find(kSubprotocol) == beast::string_view::npos) {
      ++server_.bad_requests;
      return reply(http::status::bad_request, "a Foxglove WebSocket (subprotocol foxglove.websocket.v1) only\n");
    }
    if (server_.live_clients.load() >= server_.options.max_clients) {
      ++server_.refused_full;
      return reply(http::status::service_unavailable, "too many Foxglove clients\n");
    }
    ++server_.live_clients;
    stream_.expires_never();
    auto session = std::make_shared<FoxgloveSession>(stream_.release_socket(), server_);
    session->counted_ = true;
    server_.sessions.push_back(session);
    session->start(std::move(request));
  }

  void reply(http::status status, const char* body) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "telemanip-foxglove");
    res->set(http::field::content_type, "text/plain");
    res->keep_alive(false);
    res->body() = body;
    res->prepare_payload();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    });
  }

  beast::tcp_stream stream_;
  FoxgloveServer::Impl& server_;
  beast::flat_buffer buffer_;
  http::request_parser<http::empty_body> parser_;
};

std::string FoxgloveServer::Impl::server_info() const {
  return json{{"op", "serverInfo"},
              {"name", options.name},
              {"capabilities", json::array()},
              {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}}
      .dump();
}

void FoxgloveServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) std::make_shared<FoxgloveHandshake>(std::move(socket), *this)->read();
    accept();
  });
}

void FoxgloveServer::Impl::schedule_flush() {
  flush_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / options.flush_hz)));
  flush_timer.async_wait([this](beast::error_code ec) {
    if (ec) return;
    flush();
    schedule_flush();
  });
}

void FoxgloveServer::Impl::flush() {
  std::vector<Pending> batch;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    batch.swap(pending);
  }
  sessions.remove_if([](const std::weak_ptr<FoxgloveSession>& s) { return s.expired(); });
  if (batch.empty()) return;
  for (auto& weak : sessions)
    if (auto s = weak.lock()) s->offer(batch);
}

FoxgloveServer::FoxgloveServer(FoxgloveOptions options) : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  I.options = std::move(options);
  open_listener(I.acceptor, I.options.bind, "--foxglove");
  I.port = I.acceptor.local_endpoint().port();
  I.accept();
  I.schedule_flush();
  I.thread = std::thread([&I] {
    run_as_background_thread(10);  // a view: below the loops
    I.io.run();
  });
}

FoxgloveServer::~FoxgloveServer() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void FoxgloveServer::add_channel(std::uint16_t id, const std::string& topic, const std::string& schema_name,
                                 std::string_view jsonschema) {
  FoxgloveChannel c{id, topic, schema_name, std::string(jsonschema)};
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->channels.push_back(c);
  }
  asio::post(impl_->io, [this, c] {
    for (auto& weak : impl_->sessions)
      if (auto s = weak.lock()) s->advertise_channels({c});
  });
}

void FoxgloveServer::message(std::uint16_t id, std::uint64_t log_time_ns, std::string_view json_text) {
  if (id >= impl_->subscribers.size() || impl_->subscribers[id].load(std::memory_order_relaxed) <= 0) return;
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->pending.push_back({id, log_time_ns, std::string(json_text)});
}

std::uint16_t FoxgloveServer::port() const {
  return impl_->port;
}

std::string FoxgloveServer::url() const {
  return viewer_url("ws", impl_->options.bind.address, impl_->port, impl_->options.token);
}

JsonObject FoxgloveServer::summary() const {
  const auto& I = *impl_;
  return JsonObject()
      .add("port", static_cast<std::int64_t>(I.port))
      .add("clients_accepted", I.accepted.load())
      .add("clients_refused_full", I.refused_full.load())
      .add("unauthorized", I.unauthorized.load())
      .add("bad_requests", I.bad_requests.load())
      .add("slow_clients_dropped", I.slow_dropped.load())
      .add("messages_sent", I.messages_sent.load())
      .add("client_messages_ignored", I.ignored_client_messages.load());
}

void add_foxglove_options(OptionTable& t, FoxgloveCli& cli) {
  t.group("operator console");
  t.text("--foxglove", cli.bind, "ADDR:PORT",
         "serve the run's channels live over the Foxglove WebSocket protocol (Foxglove, Lichtblick) on ADDR:PORT "
         "(port 0: any), read-only; the same channels as --record; a non-loopback address needs --key-file "
         "(viewers then need the printed token)");
  t.integer("--foxglove-max-clients", cli.max_clients, "", Range::closed(1, 100), "Foxglove clients at once");
}

std::optional<FoxgloveOptions> finish_foxglove_options(const FoxgloveCli& cli, const unsigned char* key,
                                                       std::size_t key_size, const std::string& name) {
  if (cli.bind.empty()) return std::nullopt;
  FoxgloveOptions o;
  o.bind = parse_endpoint(cli.bind, true);
  o.max_clients = cli.max_clients;
  o.name = name;
  o.token = viewer_token("--foxglove", cli.bind, o.bind, key, key_size);
  return o;
}

std::unique_ptr<FoxgloveServer> open_foxglove(const std::optional<FoxgloveOptions>& options) {
  if (!options) return nullptr;
  auto server = std::make_unique<FoxgloveServer>(*options);
  spdlog::info("foxglove: {}", server->url());
  return server;
}

}  // namespace telemanip::console
