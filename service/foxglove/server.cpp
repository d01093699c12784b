#include "foxglove/server.hpp"

#include "foxglove/foxglove_assets.hpp"
#include "foxglove/protocol.hpp"

#include "dualpose.h"  // dualpose_msg_ServiceStatus (idlc)

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

namespace dualpose::service::foxglove {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

constexpr auto kHttpTimeout = std::chrono::seconds(30);
constexpr std::size_t kMaxClientMessage = 64 * 1024;  // subscribe lists; nothing a client sends is larger

std::string endpoint_text(const tcp::endpoint& e) {
  const auto a = e.address();
  return (a.is_v6() ? "[" + a.to_string() + "]" : a.to_string()) + ":" + std::to_string(e.port());
}

/// The compiled-in file of an HTTP path: "/" is the page, "/x" is web/x; nothing outside web/.
const Asset* asset_of_target(std::string_view target) {
  target = target.substr(0, target.find_first_of("?#"));
  if (target.empty() || target.front() != '/' || target.find("..") != std::string_view::npos) return nullptr;
  if (target == "/") target = "/index.html";
  return find_asset("web" + std::string(target));
}

}  // namespace

class WsSession;
class HttpSession;

class Server::Impl {
 public:
  Impl(ServerOptions options, std::shared_ptr<spdlog::logger> log)
      : options_(std::move(options)),
        log_(std::move(log)),
        ring_(options_.ring_capacity),
        acceptor_(ioc_),
        wake_(ioc_),
        drop_timer_(ioc_) {
    beast::error_code ec;
    const auto address = asio::ip::make_address(options_.bind, ec);
    if (ec) throw std::runtime_error("foxglove: \"" + options_.bind + "\" is not an IP address");
    const tcp::endpoint endpoint(address, options_.port);
    const auto fail = [&](const char* what) {
      throw std::runtime_error("foxglove: cannot " + std::string(what) + " " + endpoint_text(endpoint) + ": " +
                               ec.message());
    };
    if (acceptor_.open(endpoint.protocol(), ec); ec) fail("open a socket for");
    if (acceptor_.set_option(asio::socket_base::reuse_address(true), ec); ec) fail("set SO_REUSEADDR on");
    if (acceptor_.bind(endpoint, ec); ec) fail("bind");
    if (acceptor_.listen(asio::socket_base::max_listen_connections, ec); ec) fail("listen on");
    bound_ = acceptor_.local_endpoint();
    const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd < 0) throw std::runtime_error(std::string("foxglove: eventfd: ") + std::strerror(errno));
    wake_.assign(fd);
    batch_.reserve(options_.max_batch);
    batch_at_.reserve(options_.max_batch);
    session_id_ = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  }

  ~Impl() { stop(); }

  // ---- receive path (any thread, under the pipeline's lock) ----------------------------------------

  class Sink final : public PoseSink {
   public:
    explicit Sink(Impl& impl) : impl_(impl) {}
    PublishCount publish(const PoseUpdate& update) noexcept override {
      if (!impl_.wants_poses_.load(std::memory_order_relaxed)) return {};
      if (impl_.ring_.push(update)) impl_.wake();
      return {};  // Foxglove frames are not DDS/LCM messages: poses_published does not count them
    }
    /// A body's own channels go with it (whether it is gone or moved to another shard): the leave
    /// goes in the ring, in order with the updates, or, when the ring is full, is marked on the
    /// server's record of the body (see "Bodies and their leaves" below): it is never dropped.
    void forget(const BodyName& body, Leave) noexcept override {
      if (impl_.body_factories_.empty()) return;
      if (impl_.ring_.full())  // the server thread may make room at any moment: a mark is as good
        impl_.leave_without_room(body);
      else
        (void)impl_.ring_.push_gone(body);
      impl_.wake();
    }
    /// A client subscribed to a pose channel (or the first one connected, with per-body channels).
    bool wants_catch_up() const noexcept override { return impl_.catch_up_wanted_.load(std::memory_order_relaxed); }
    void begin_catch_up(CatchUpFor why) noexcept override {
      impl_.catch_up_wanted_.store(false, std::memory_order_relaxed);
      take_over_ = why == CatchUpFor::TakeOver;
    }
    /// For a new subscriber, a body's latest pose is not a new sample (marked so in the ring);
    /// after a take-over it is news to everyone.
    PublishCount catch_up(const PoseUpdate& update) noexcept override {
      if (take_over_) return publish(update);
      if (impl_.wants_poses_.load(std::memory_order_relaxed) && impl_.ring_.push(update, true)) impl_.wake();
      return {};
    }

   private:
    Impl& impl_;
    bool take_over_ = false;  // the catch-up under way (main loop)
  };

  /// The receive path's side of a leave that found the ring full: marks the body's record, if the
  /// server has one, with the ring's position now; and puts off new bodies from the updates
  /// before it, as the body may be among them.
  void leave_without_room(const BodyName& body) noexcept {
    {
      std::lock_guard lock(bodies_mutex_);
      const std::uint64_t at = ring_.pushed();
      defer_before_ = at;
      if (const auto it = bodies_.find(body.view()); it != bodies_.end()) {
        Body& b = it->second;
        b.left_at = at;
        if (!b.left) {
          b.left = true;
          b.next_left = std::exchange(left_, &b);
        }
      }
    }
    leaves_marked_.store(true, std::memory_order_release);
  }

  /// The sink wants a catch-up (every body's latest pose, for a new subscriber); server thread.
  void request_catch_up() noexcept {
    catch_up_wanted_.store(true, std::memory_order_relaxed);
    if (wake_main_loop_) wake_main_loop_();
  }

  /// At most one eventfd write per batch: the server thread clears the flag before it drains.
  void wake() noexcept {
    if (wake_pending_.exchange(true, std::memory_order_acq_rel)) return;
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake_.native_handle(), &one, sizeof(one));
  }

  void publish_status(const StatusReport& s) noexcept {
    try {
      std::lock_guard lock(status_mutex_);
      status_ = s;
      status_pending_ = true;
    } catch (...) {  // out of memory for the counters' names: this period's status is not sent
      return;
    }
    wake();
  }

  // ---- lifecycle ----------------------------------------------------------------------------------

  void start(std::function<void()> wake_main_loop) {
    if (thread_.joinable()) return;
    wake_main_loop_ = std::move(wake_main_loop);
    do_accept();
    wait_for_wake();
    arm_drop_timer();
    thread_ = std::thread([this] { run(); });
    log_->info("foxglove: {} on {} ({} channels); web view {}", kSubprotocol, websocket_url(), channels_.size(),
               page_url());
  }

  void stop() noexcept;

  void run() noexcept {
    for (;;) {
      try {
        ioc_.run();
        return;
      } catch (const std::exception& e) {  // a handler threw: log it and keep serving
        try {
          log_->error("foxglove: {}", e.what());
        } catch (...) {
        }
      }
    }
  }

  std::string websocket_url() const { return "ws://" + endpoint_text(bound_); }
  std::string page_url() const { return "http://" + endpoint_text(bound_) + "/"; }

  // ---- server thread --------------------------------------------------------------------------------

  void do_accept();
  void wait_for_wake() {
    wake_.async_wait(asio::posix::stream_descriptor::wait_read, [this](beast::error_code ec) {
      if (ec) return;
      std::uint64_t count;
      [[maybe_unused]] const ssize_t n = ::read(wake_.native_handle(), &count, sizeof(count));
      drain();
      wait_for_wake();
    });
  }

  /// Everything the receive path and the status loop handed over since the last call.
  void drain() {
    wake_pending_.exchange(false, std::memory_order_acq_rel);  // pairs with wake(): a later push wakes again
    std::optional<StatusReport> status;
    {
      std::lock_guard lock(status_mutex_);
      if (status_pending_) status = std::move(status_), status_pending_ = false;
    }
    if (status) fan_out_status(*status);
    batch_.clear();
    batch_at_.clear();
    std::size_t taken = 0;
    PoseRing::Entry e;
    for (std::uint64_t at = ring_.popped(); taken < options_.max_batch && ring_.pop(e); ++at) {
      ++taken;
      if (!e.gone) {
        batch_.push_back(e);
        batch_at_.push_back(at);
        continue;
      }
      fan_out_poses();  // the poses from before the body left go out first
      batch_.clear();
      batch_at_.clear();
      body_gone(e.body.view());
    }
    fan_out_poses();
    take_marked_leaves();
    if (deferred_) {  // the live bodies among those put off get their channels from a catch-up's updates
      deferred_ = false;
      request_catch_up();
    }
    // A full batch: let the sockets drain in between, then take the next one.
    if (taken == options_.max_batch) asio::post(ioc_, [this] { drain(); });
  }

  /// Every channel of `feed` with a subscriber: encode(channel, messages), then to its subscribers.
  template <class Encode>
  void fan_out(Channel::Feed feed, Encode&& encode);
  void fan_out_poses();
  void fan_out_status(const StatusReport& status);
  void send(std::uint32_t channel, const Messages& messages);
  /// Channel id of a new channel; per_body: fed its body's updates only.
  std::uint32_t add_channel_slot(std::unique_ptr<Channel> channel, bool per_body);
  void send_to_all(const std::string& text);
  /// The channels of the batch's bodies not seen before, made and advertised to every client.
  void advertise_new_bodies();
  void fan_out_per_body();
  /// A leave from the ring: the body's channels are withdrawn.
  void body_gone(std::string_view body);
  struct Body;
  /// Withdraws the channels of a body no longer in bodies_.
  void withdraw(const Body& gone);
  /// The bodies marked by leave_without_room() that sent nothing since: withdrawn.
  void take_marked_leaves();
  void remove_subscriber(std::uint32_t channel, WsSession& s, std::uint32_t subscription);
  struct Slot;
  /// messages_ = what encode(*slot.channel, messages_) makes; false (counted, logged) when it throws.
  template <class Encode>
  bool encode_into(const Slot& slot, Encode&& encode);
  bool encode_into(const Slot& slot, std::span<const PoseRing::Entry> batch) {
    return encode_into(slot, [&](Channel& c, Messages& out) { c.encode(batch, out); });
  }
  void send_last(Slot& slot, WsSession& s, std::uint32_t subscription);

  void on_open(const std::shared_ptr<WsSession>& s);
  void on_text(WsSession& s, std::string_view text);
  void on_close(WsSession& s);
  void update_wants_poses() noexcept;
  void arm_drop_timer();

  ServerOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  struct Slot {
    std::unique_ptr<Channel> channel;
    bool per_body = false;  // made by a BodyChannels factory: fed its body's updates only
    std::vector<std::pair<WsSession*, std::uint32_t>> subscribers;  // (session, subscription id)
    std::optional<PoseRing::Entry> last;  // per_body: the body's latest update, for a new subscriber
  };
  /// The advertised channels by id, in the order added; an unadvertised body's ids are not reused.
  std::map<std::uint32_t, Slot> channels_;
  std::uint32_t next_channel_id_ = 0;
  std::vector<std::unique_ptr<BodyChannels>> body_factories_;  // set before start(), read by the sink

  // ---- Bodies and their leaves ----------------------------------------------------------------
  // A body's leave (Sink::forget) normally travels in the ring, in order with its updates. A ring
  // full of updates the server thread has not taken has no room for it, and the receive path may
  // neither wait nor allocate; yet a lost leave would keep the body's channels advertised for
  // ever. So such a leave is written where no capacity can run out: on the
  // server's own record of the body (bodies_, one per body it took an update of), under a small
  // mutex that the receive path takes only then, with the ring position at the leave. After each
  // drain the server thread withdraws each marked body that sent nothing from after that position
  // (one that did came back, and keeps its channels). A leave of a body with no record yet (its
  // first updates still in the ring) has nothing to mark: then no update from before the latest
  // such leave makes a new record (defer_before_), and the server asks for a catch-up instead,
  // which brings every live body's latest pose again from after it: a live body gets its channels
  // from that, a gone one never.
  /// What the server knows of one body.
  struct Body {
    std::vector<std::uint32_t> ids;  ///< its own channels (none: a name no factory takes, or over the cap)
    bool over_cap = false;           ///< had none for max_body_channels: tries again at each update
    std::uint64_t seen_at = 0;       ///< ring position of its latest update taken (server thread)
    // A leave that found the ring full (leave_without_room), under bodies_mutex_:
    bool left = false;                  ///< on the list of marked bodies (left_)
    std::uint64_t left_at = 0;          ///< the ring's pushed() then: the updates before it came before the leave
    Body* next_left = nullptr;          ///< the list
    const std::string* name = nullptr;  ///< its key in bodies_
  };
  using Bodies = std::unordered_map<std::string, Body, Hash, std::equal_to<>>;
  /// The record of `name`, made at its update at ring position `at`; end() when that update may
  /// come from before the body left (defer_before_): put off.
  Bodies::iterator add_body(std::string_view name, std::uint64_t at);
  /// Removes a marked body from the list (under bodies_mutex_).
  void unlink_left(Body& body) noexcept;
  /// Bodies the server took an update of (while a client was connected). Changed by the server
  /// thread only, under bodies_mutex_; read by it freely; the receive path looks a body up here
  /// (under the mutex) only to mark its leave.
  Bodies bodies_;
  std::mutex bodies_mutex_;
  Body* left_ = nullptr;            // the marked bodies, under bodies_mutex_
  std::uint64_t defer_before_ = 0;  // under bodies_mutex_: no new record from an update before this
  std::atomic<bool> leaves_marked_{false};
  bool deferred_ = false;      // server thread: a new body was put off since the last drain
  std::vector<Body> leaving_;  // server thread: the marked bodies withdrawn by one take_marked_leaves()
  std::size_t bodies_over_cap_ = 0;
  std::size_t bodies_with_channels_ = 0;
  bool cap_logged_ = false;
  std::function<void()> wake_main_loop_;
  std::atomic<bool> catch_up_wanted_{false};  // Sink::wants_catch_up()
  PoseRing ring_;
  Sink sink_{*this};
  ServerStats stats_;
  std::atomic<bool> wants_poses_{false};
  std::atomic<bool> wake_pending_{false};
  std::mutex status_mutex_;
  StatusReport status_;
  bool status_pending_ = false;
  std::string session_id_;
  tcp::endpoint bound_;

  // Destroyed in reverse order: the sessions and sockets before the io_context.
  asio::io_context ioc_{1};
  tcp::acceptor acceptor_;
  asio::posix::stream_descriptor wake_;
  asio::steady_timer drop_timer_;
  std::set<std::shared_ptr<WsSession>> sessions_;
  std::vector<std::weak_ptr<HttpSession>> http_sessions_;  // open plain HTTP connections (closed by stop())
  std::vector<PoseRing::Entry> batch_;
  std::vector<std::uint64_t> batch_at_;  // the ring position of each of batch_
  Messages messages_;
  std::uint64_t dropped_logged_ = 0, updates_dropped_logged_ = 0;
  std::thread thread_;
};

// ---- one WebSocket client -------------------------------------------------------------------------

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Server::Impl& server, beast::tcp_stream&& stream, std::string peer)
      : server_(server), ws_(std::move(stream)), peer_(std::move(peer)) {}

  void run(http::request<http::string_body> request) {
    beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts from here on
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, "dualposed");
      res.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
    }));
    ws_.read_message_max(kMaxClientMessage);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->fail("handshake", ec);
      self->server_.on_open(self);
      self->read();
    });
  }

  const std::string& peer() const noexcept { return peer_; }

  /// Protocol messages (serverInfo, advertise, status): never dropped, a handful per client.
  void send_text(std::string text) {
    queue_.push_back({true, {}, std::make_shared<const std::string>(std::move(text))});
    write();
  }

  /// A Message Data frame; a full queue drops its oldest waiting frame (the one being written stays).
  void send_data(std::uint32_t subscription, std::uint64_t log_time_ns, const Payload& payload) {
    if (closed_) return;
    if (data_waiting_ >= server_.options_.client_queue) {
      const auto oldest = std::find_if(queue_.begin(), queue_.end(), [](const Frame& f) { return !f.text; });
      if (oldest != queue_.end()) {
        queue_.erase(oldest);
        --data_waiting_;
        ++dropped_;
        server_.stats_.messages_dropped.fetch_add(1, std::memory_order_relaxed);
      }
    }
    queue_.push_back({false, message_data_header(subscription, log_time_ns), payload});
    ++data_waiting_;
    write();
  }

  /// Subscription id -> channel id.
  std::unordered_map<std::uint32_t, std::uint32_t> subscriptions;
  std::uint64_t dropped() const noexcept { return dropped_; }
  std::uint64_t sent() const noexcept { return sent_; }

  void close() {
    if (closed_) return;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  struct Frame {
    bool text;
    std::array<std::uint8_t, kMessageDataHeader> header;
    Payload payload;
  };

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->fail("read", ec);
      if (self->ws_.got_text()) {
        const auto data = self->buffer_.cdata();
        self->server_.on_text(*self, std::string_view(static_cast<const char*>(data.data()), data.size()));
      } else {
        self->send_text(status(2, "binary client messages are not supported (no clientPublish, no services)"));
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  void write() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    in_flight_ = std::move(queue_.front());  // its buffers stay put while the queue changes
    queue_.pop_front();
    if (!in_flight_.text) --data_waiting_;
    ws_.text(in_flight_.text);
    const auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->fail("write", ec);
      if (!self->in_flight_.text) {
        ++self->sent_;
        self->server_.stats_.messages_sent.fetch_add(1, std::memory_order_relaxed);
      }
      self->in_flight_.payload.reset();
      self->write();
    };
    if (in_flight_.text) {
      ws_.async_write(asio::buffer(*in_flight_.payload), done);
    } else {
      const std::array<asio::const_buffer, 2> buffers{asio::buffer(in_flight_.header),
                                                      asio::buffer(*in_flight_.payload)};
      ws_.async_write(buffers, done);
    }
  }

  void fail(const char* what, beast::error_code ec) {
    if (closed_) return;
    closed_ = true;
    queue_.clear();
    data_waiting_ = 0;
    const bool normal = ec == websocket::error::closed || ec == asio::error::eof ||
                        ec == asio::error::connection_reset || ec == asio::error::operation_aborted;
    try {
      if (!normal) server_.log_->info("foxglove: client {}: {} failed: {}", peer_, what, ec.message());
    } catch (...) {
    }
    server_.on_close(*this);
  }

  Server::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::deque<Frame> queue_;  // waiting to be written
  Frame in_flight_{};        // being written (writing_)
  std::size_t data_waiting_ = 0;
  bool writing_ = false;
  bool closed_ = false;
  std::uint64_t dropped_ = 0, sent_ = 0;
};

// ---- one plain HTTP connection (may become a WebSocket) -------------------------------------------

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(Server::Impl& server, tcp::socket&& socket) : server_(server), stream_(std::move(socket)) {
    beast::error_code ec;
    const auto remote = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? std::string("?") : endpoint_text(remote);
  }

  void read() {
    parser_.emplace();
    parser_->body_limit(kMaxClientMessage);
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;  // closed, timed out or not HTTP: nothing to answer
      self->on_request(self->parser_->release());
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }

 private:
  void on_request(http::request<http::string_body> req) {
    if (websocket::is_upgrade(req)) {
      const auto offered = req[http::field::sec_websocket_protocol];
      if (std::string_view(offered.data(), offered.size()).find(kSubprotocol) == std::string_view::npos)
        return respond(req, http::status::bad_request, "text/plain; charset=utf-8",
                       "dualposed speaks the WebSocket subprotocol " + std::string(kSubprotocol) + " only\n");
      std::make_shared<WsSession>(server_, std::move(stream_), peer_)->run(std::move(req));
      return;
    }
    server_.stats_.http_requests.fetch_add(1, std::memory_order_relaxed);
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return respond(req, http::status::method_not_allowed, "text/plain; charset=utf-8", "GET or HEAD only\n");
    const Asset* asset = asset_of_target(std::string_view(req.target().data(), req.target().size()));
    if (asset == nullptr) return respond(req, http::status::not_found, "text/plain; charset=utf-8", "not found\n");
    auto res = std::make_shared<http::response<http::span_body<const char>>>(
        http::status::ok, req.version(),
        http::span_body<const char>::value_type(asset->data.data(), asset->data.size()));
    res->set(http::field::server, "dualposed");
    res->set(http::field::content_type, std::string(asset->content_type));
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req.keep_alive());
    res->prepare_payload();
    if (req.method() == http::verb::head) res->body() = {};
    write(res);
  }

  void respond(const http::request<http::string_body>& req, http::status code, const char* type, std::string body) {
    auto res = std::make_shared<http::response<http::string_body>>(code, req.version(), std::move(body));
    res->set(http::field::server, "dualposed");
    res->set(http::field::content_type, type);
    res->keep_alive(req.keep_alive());
    res->prepare_payload();
    write(res);
  }

  template <class Response>
  void write(const std::shared_ptr<Response>& res) {
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }

  Server::Impl& server_;
  beast::tcp_stream stream_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

// ---- Server::Impl, the server thread's side -------------------------------------------------------

void Server::Impl::do_accept() {
  acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) {
      auto session = std::make_shared<HttpSession>(*this, std::move(socket));
      std::erase_if(http_sessions_, [](const std::weak_ptr<HttpSession>& w) { return w.expired(); });
      http_sessions_.push_back(session);
      session->read();
    }
    do_accept();
  });
}

void Server::Impl::stop() noexcept {
  if (!thread_.joinable()) return;
  asio::post(ioc_, [this] {
    beast::error_code ec;
    acceptor_.close(ec);
    wake_.cancel(ec);
    drop_timer_.cancel();
    for (const auto& s : std::vector<std::shared_ptr<WsSession>>(sessions_.begin(), sessions_.end())) s->close();
    for (const auto& w : http_sessions_)
      if (const auto h = w.lock()) h->close();
  });
  // The closed sockets' handlers run, then nothing is left: run() returns; bounded for a stuck peer.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!ioc_.stopped() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ioc_.stop();
  thread_.join();
  try {
    log_->info("foxglove: stopped: {} connections, {} frames sent, {} dropped for slow clients, {} updates dropped",
               stats_.connections.load(), stats_.messages_sent.load(), stats_.messages_dropped.load(), ring_.dropped());
  } catch (...) {
  }
}

void Server::Impl::on_open(const std::shared_ptr<WsSession>& s) {
  sessions_.insert(s);
  stats_.clients.store(static_cast<std::uint32_t>(sessions_.size()), std::memory_order_relaxed);
  stats_.connections.fetch_add(1, std::memory_order_relaxed);
  s->send_text(server_info(options_.name, session_id_));
  std::vector<std::pair<std::uint32_t, const ChannelSpec*>> list;
  for (const auto& [id, slot] : channels_) list.emplace_back(id, &slot.channel->spec());
  s->send_text(advertise(list));
  log_->info("foxglove: client {} connected ({} open)", s->peer(), sessions_.size());
  // The first client: bodies' own channels are learnt from pose updates, which flow only while
  // someone is connected, so every body's latest pose comes once (and makes its channels).
  const bool first = !wants_poses_.load(std::memory_order_relaxed);
  update_wants_poses();
  if (first && !body_factories_.empty()) request_catch_up();
}

void Server::Impl::on_text(WsSession& s, std::string_view text) {
  ClientMessage message;
  try {
    message = parse_client_message(text);
  } catch (const std::exception& e) {
    s.send_text(status(2, std::string("not a foxglove.websocket.v1 message: ") + e.what()));
    return;
  }
  if (const auto* sub = std::get_if<Subscribe>(&message)) {
    bool pose_channel = false;
    for (const Subscribe::Item& item : sub->subscriptions) {
      const auto slot = channels_.find(item.channel_id);
      if (slot == channels_.end()) {
        s.send_text(status(1, "subscribe: no channel " + std::to_string(item.channel_id)));
        continue;
      }
      if (!s.subscriptions.emplace(item.id, item.channel_id).second) {
        s.send_text(status(1, "subscribe: subscription id " + std::to_string(item.id) + " is in use"));
        continue;
      }
      slot->second.subscribers.emplace_back(&s, item.id);
      if (slot->second.per_body)
        send_last(slot->second, s, item.id);  // its body's latest update, to this subscription only
      else
        pose_channel = pose_channel || slot->second.channel->feed() == Channel::Feed::Poses;
    }
    update_wants_poses();
    if (pose_channel) request_catch_up();
  } else if (const auto* unsub = std::get_if<Unsubscribe>(&message)) {
    for (std::uint32_t id : unsub->subscription_ids) {
      const auto it = s.subscriptions.find(id);
      if (it == s.subscriptions.end()) continue;  // the spec allows unsubscribing twice
      remove_subscriber(it->second, s, id);
      s.subscriptions.erase(it);
    }
    update_wants_poses();
  } else {
    s.send_text(status(1, "\"" + std::get<Unsupported>(message).op + "\" is not supported by dualposed"));
  }
}

void Server::Impl::on_close(WsSession& s) {
  for (const auto& [id, channel] : s.subscriptions) remove_subscriber(channel, s, id);
  s.subscriptions.clear();
  log_->info("foxglove: client {} disconnected ({} frames sent, {} dropped)", s.peer(), s.sent(), s.dropped());
  const auto it = std::find_if(sessions_.begin(), sessions_.end(), [&](const auto& p) { return p.get() == &s; });
  if (it != sessions_.end()) sessions_.erase(it);  // may destroy s: nothing of it is used after this
  stats_.clients.store(static_cast<std::uint32_t>(sessions_.size()), std::memory_order_relaxed);
  update_wants_poses();
}

void Server::Impl::remove_subscriber(std::uint32_t channel, WsSession& s, std::uint32_t subscription) {
  const auto slot = channels_.find(channel);
  if (slot == channels_.end()) return;
  auto& list = slot->second.subscribers;
  list.erase(std::remove(list.begin(), list.end(), std::make_pair(&s, subscription)), list.end());
}

void Server::Impl::update_wants_poses() noexcept {
  bool wants = !body_factories_.empty() && !sessions_.empty();
  for (const auto& [id, slot] : channels_)
    wants = wants || (slot.channel->feed() == Channel::Feed::Poses && !slot.subscribers.empty());
  wants_poses_.store(wants, std::memory_order_relaxed);
}

void Server::Impl::send(std::uint32_t channel, const Messages& messages) {
  // A copy: a session may close (and unsubscribe) while being sent to.
  const auto slot = channels_.find(channel);
  if (slot == channels_.end()) return;
  const auto subscribers = slot->second.subscribers;
  for (const auto& [log_time, payload] : messages.items())
    for (const auto& [session, subscription] : subscribers) session->send_data(subscription, log_time, payload);
}

template <class Encode>
bool Server::Impl::encode_into(const Slot& slot, Encode&& encode) {
  messages_.clear();
  try {
    encode(*slot.channel, messages_);
    return true;
  } catch (const std::exception& ex) {
    stats_.encode_failures.fetch_add(1, std::memory_order_relaxed);
    log_->warn("foxglove: channel {}: {}", slot.channel->spec().topic, ex.what());
    return false;
  }
}

template <class Encode>
void Server::Impl::fan_out(Channel::Feed feed, Encode&& encode) {
  for (const auto& [id, slot] : channels_) {
    if (slot.subscribers.empty() || slot.per_body || slot.channel->feed() != feed) continue;
    if (encode_into(slot, encode)) send(id, messages_);
  }
}

void Server::Impl::fan_out_poses() {
  if (batch_.empty()) return;
  if (!body_factories_.empty()) advertise_new_bodies();
  fan_out(Channel::Feed::Poses,
          [&](Channel& c, Messages& out) { c.encode(std::span<const PoseRing::Entry>(batch_), out); });
  if (bodies_with_channels_ > 0) fan_out_per_body();
}

std::uint32_t Server::Impl::add_channel_slot(std::unique_ptr<Channel> channel, bool per_body) {
  const std::uint32_t id = next_channel_id_++;
  channels_.emplace(id, Slot{std::move(channel), per_body, {}, std::nullopt});
  return id;
}

void Server::Impl::send_to_all(const std::string& text) {
  for (const auto& s : sessions_) s->send_text(text);
}

Server::Impl::Bodies::iterator Server::Impl::add_body(std::string_view name, std::uint64_t at) {
  std::lock_guard lock(bodies_mutex_);
  if (at < defer_before_) {
    deferred_ = true;
    return bodies_.end();
  }
  const auto it = bodies_.try_emplace(std::string(name)).first;
  it->second.name = &it->first;
  it->second.seen_at = at;
  return it;
}

void Server::Impl::advertise_new_bodies() {
  std::vector<std::pair<std::uint32_t, const ChannelSpec*>> added;
  for (std::size_t i = 0; i < batch_.size(); ++i) {
    const std::string_view name = batch_[i].body.view();
    auto it = bodies_.find(name);
    if (it != bodies_.end()) {
      it->second.seen_at = batch_at_[i];
      if (!it->second.over_cap) continue;  // it has its channels, or none to have
    } else if (it = add_body(name, batch_at_[i]); it == bodies_.end()) {
      continue;
    }
    Body& body = it->second;
    if (bodies_with_channels_ >= options_.max_body_channels) {
      if (!body.over_cap) ++bodies_over_cap_;
      body.over_cap = true;
      if (!cap_logged_)
        log_->warn(
            "foxglove: {} bodies have channels of their own (foxglove.max_body_channels); \"{}\" and later ones "
            "get none",
            options_.max_body_channels, name);
      cap_logged_ = true;
      continue;
    }
    if (body.over_cap) --bodies_over_cap_;
    body.over_cap = false;
    for (const auto& factory : body_factories_) {
      try {
        if (std::unique_ptr<Channel> c = factory->make(name)) body.ids.push_back(add_channel_slot(std::move(c), true));
      } catch (const std::exception& ex) {
        stats_.encode_failures.fetch_add(1, std::memory_order_relaxed);
        log_->warn("foxglove: no channel for body \"{}\": {}", name, ex.what());
      }
    }
    for (const std::uint32_t id : body.ids) added.emplace_back(id, &channels_.at(id).channel->spec());
    if (!body.ids.empty()) ++bodies_with_channels_;
  }
  stats_.body_channels.store(static_cast<std::uint32_t>(bodies_with_channels_), std::memory_order_relaxed);
  stats_.bodies_over_cap.store(static_cast<std::uint32_t>(bodies_over_cap_), std::memory_order_relaxed);
  if (!added.empty() && !sessions_.empty()) send_to_all(advertise(added));
}

void Server::Impl::fan_out_per_body() {
  for (const PoseRing::Entry& e : batch_) {
    const auto it = bodies_.find(e.body.view());
    if (it == bodies_.end()) continue;
    for (const std::uint32_t id : it->second.ids) {
      Slot& slot = channels_.at(id);
      slot.last = e;
      // A catch-up repeats the latest pose: its subscribers had it (a new one gets `last`).
      if (e.catch_up || slot.subscribers.empty()) continue;
      if (encode_into(slot, std::span<const PoseRing::Entry>(&e, 1))) send(id, messages_);
    }
  }
}

void Server::Impl::send_last(Slot& slot, WsSession& s, std::uint32_t subscription) {
  if (!slot.last || !encode_into(slot, std::span<const PoseRing::Entry>(&*slot.last, 1))) return;
  for (const auto& [log_time, payload] : messages_.items()) s.send_data(subscription, log_time, payload);
}

void Server::Impl::unlink_left(Body& body) noexcept {
  for (Body** p = &left_; *p != nullptr; p = &(*p)->next_left) {
    if (*p == &body) {
      *p = body.next_left;
      break;
    }
  }
  body.left = false;
  body.next_left = nullptr;
}

void Server::Impl::body_gone(std::string_view name) {
  Body gone;
  {
    std::lock_guard lock(bodies_mutex_);
    const auto it = bodies_.find(name);
    if (it == bodies_.end()) return;
    if (it->second.left) unlink_left(it->second);  // marked before it came back: gone now anyway
    gone = std::move(it->second);
    bodies_.erase(it);
  }
  withdraw(gone);
}

void Server::Impl::take_marked_leaves() {
  if (!leaves_marked_.exchange(false, std::memory_order_acquire)) return;
  leaving_.clear();
  {
    std::lock_guard lock(bodies_mutex_);
    for (Body* b = std::exchange(left_, nullptr); b != nullptr;) {
      Body* const next = std::exchange(b->next_left, nullptr);
      b->left = false;
      if (b->seen_at < b->left_at) {  // nothing of it since it left
        const auto it = bodies_.find(*b->name);
        leaving_.push_back(std::move(it->second));
        bodies_.erase(it);
      }
      b = next;
    }
  }
  for (const Body& gone : leaving_) withdraw(gone);
  leaving_.clear();
}

void Server::Impl::withdraw(const Body& gone) {
  if (gone.over_cap) --bodies_over_cap_;
  stats_.bodies_over_cap.store(static_cast<std::uint32_t>(bodies_over_cap_), std::memory_order_relaxed);
  if (gone.ids.empty()) return;
  for (const std::uint32_t id : gone.ids) {
    const auto slot = channels_.find(id);
    for (const auto& [session, subscription] : slot->second.subscribers) session->subscriptions.erase(subscription);
    channels_.erase(slot);
  }
  --bodies_with_channels_;
  stats_.body_channels.store(static_cast<std::uint32_t>(bodies_with_channels_), std::memory_order_relaxed);
  send_to_all(unadvertise(gone.ids));
  update_wants_poses();
}

void Server::Impl::fan_out_status(const StatusReport& status) {
  const Channel::ServerCounters counters{stats_.clients.load(std::memory_order_relaxed),
                                         stats_.messages_dropped.load(std::memory_order_relaxed), ring_.dropped()};
  fan_out(Channel::Feed::Status, [&](Channel& c, Messages& out) { c.encode(status, counters, out); });
}

void Server::Impl::arm_drop_timer() {
  drop_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.drop_log_interval_s)));
  drop_timer_.async_wait([this](beast::error_code ec) {
    if (ec) return;
    const std::uint64_t dropped = stats_.messages_dropped.load(std::memory_order_relaxed);
    if (dropped != dropped_logged_) {
      std::string per_client;
      for (const auto& s : sessions_)
        if (s->dropped()) per_client += fmt::format(" {}={}", s->peer(), s->dropped());
      log_->warn("foxglove: {} frames dropped so far for clients that do not keep up (queue {} frames); open:{}",
                 dropped, options_.client_queue, per_client.empty() ? " none" : per_client);
      dropped_logged_ = dropped;
    }
    if (const std::uint64_t u = ring_.dropped(); u != updates_dropped_logged_) {
      log_->warn("foxglove: {} pose updates dropped so far (the server thread fell {} updates behind)", u,
                 ring_.capacity());
      updates_dropped_logged_ = u;
    }
    arm_drop_timer();
  });
}

// ---- Server -----------------------------------------------------------------------------------------

Server::Server(ServerOptions options, std::shared_ptr<spdlog::logger> log)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(log))) {}
Server::~Server() = default;

void Server::add_channel(std::unique_ptr<Channel> channel) {
  if (impl_->thread_.joinable()) throw std::logic_error("foxglove: add_channel after start");
  impl_->add_channel_slot(std::move(channel), false);
}
void Server::add_body_channels(std::unique_ptr<BodyChannels> factory) {
  if (impl_->thread_.joinable()) throw std::logic_error("foxglove: add_body_channels after start");
  impl_->body_factories_.push_back(std::move(factory));
}
void Server::start(std::function<void()> wake_main_loop) { impl_->start(std::move(wake_main_loop)); }
void Server::stop() noexcept { impl_->stop(); }
PoseSink& Server::sink() noexcept { return impl_->sink_; }
void Server::publish_status(const StatusReport& status) noexcept { impl_->publish_status(status); }
std::uint16_t Server::port() const noexcept { return impl_->bound_.port(); }
std::string Server::websocket_url() const { return impl_->websocket_url(); }
std::string Server::page_url() const { return impl_->page_url(); }
const ServerStats& Server::stats() const noexcept { return impl_->stats_; }
std::uint64_t Server::updates_dropped() const noexcept { return impl_->ring_.dropped(); }

void Server::add_counters(Counters& counters) const {
  const ServerStats& s = impl_->stats_;
  const auto gauge = [](const std::atomic<std::uint32_t>& a) {
    return [&a] { return static_cast<std::uint64_t>(a.load(std::memory_order_relaxed)); };
  };
  counters.add("foxglove_clients", gauge(s.clients));
  counters.add("foxglove_connections", s.connections);
  counters.add("foxglove_messages_sent", s.messages_sent);
  counters.add("foxglove_messages_dropped", s.messages_dropped);
  counters.add("foxglove_encode_failures", s.encode_failures);
  counters.add("foxglove_http_requests", s.http_requests);
  counters.add("foxglove_body_channels", gauge(s.body_channels));
  counters.add("foxglove_bodies_over_cap", gauge(s.bodies_over_cap));
  counters.add("foxglove_updates_dropped", [this] { return impl_->ring_.dropped(); });
}

}  // namespace dualpose::service::foxglove
