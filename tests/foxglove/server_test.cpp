// The Foxglove server's hand-over from the receive path, with a real WebSocket client (Boost.Beast)
// on loopback: a body's leave reaches the server thread whatever the state of the ring of pose
// updates (issue 19, defect 5: a leave that found the ring full was dropped, and the body's own
// channels stayed advertised for ever).
//
// To fill the ring at will, the test holds the server thread inside one drain: a pose channel of
// its own (GateChannel) waits in encode() while the gate is closed. The ring holds two updates.
#include "foxglove/server.hpp"
#include "pipeline/pose_sink.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
using namespace dualpose;
using namespace dualpose::service;
namespace fox = dualpose::service::foxglove;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;

constexpr auto kTimeout = 10s;

/// Holds the server thread inside encode() while closed.
class Gate {
 public:
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  void open() {
    {
      std::lock_guard lock(mutex_);
      closed_ = false;
    }
    changed_.notify_all();
  }
  /// The server thread: counts its passage, then waits while the gate is closed.
  void pass() {
    std::unique_lock lock(mutex_);
    ++entered_;
    changed_.notify_all();
    changed_.wait(lock, [&] { return !closed_; });
  }
  /// Waits until the server thread has come to the gate `n` times.
  bool wait_entered(int n) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, kTimeout, [&] { return entered_ >= n; });
  }
  int entered() {
    std::lock_guard lock(mutex_);
    return entered_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  bool closed_ = false;
  int entered_ = 0;
};

fox::ChannelSpec spec_of(std::string topic) { return {std::move(topic), "json", "test", "jsonschema", "{}"}; }

/// A pose channel whose encode() passes the gate (one message per update).
class GateChannel final : public fox::Channel {
 public:
  explicit GateChannel(Gate& gate) : gate_(gate) {}
  const fox::ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  void encode(std::span<const PoseRing::Entry> batch, fox::Messages& out) override {
    gate_.pass();
    for (const PoseRing::Entry& e : batch) out.add(static_cast<std::uint64_t>(e.stamp_ns), "{}");
  }

 private:
  Gate& gate_;
  fox::ChannelSpec spec_ = spec_of("/gate");
};

/// "/<body>/test" for every body: what the ROS 2 profile's odometry channels are to the server.
class BodyChannel final : public fox::Channel {
 public:
  explicit BodyChannel(std::string_view body) : spec_(spec_of("/" + std::string(body) + "/test")) {}
  const fox::ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  void encode(std::span<const PoseRing::Entry> batch, fox::Messages& out) override {
    for (const PoseRing::Entry& e : batch) out.add(static_cast<std::uint64_t>(e.stamp_ns), "{}");
  }

 private:
  fox::ChannelSpec spec_;
};
struct PerBody final : fox::BodyChannels {
  std::unique_ptr<fox::Channel> make(std::string_view body) override { return std::make_unique<BodyChannel>(body); }
};

/// A foxglove.websocket.v1 client: the protocol's text messages as they arrive, read on a thread
/// of its own once subscribed (the server closing the connection ends it).
class Client {
 public:
  explicit Client(std::uint16_t port) {
    ws_.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
      req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/");
    for (int i = 0; i < 2; ++i) texts_.push_back(read_text());  // serverInfo, advertise
  }
  ~Client() {
    if (reader_.joinable()) reader_.join();
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Subscribes to channel `channel` (subscription id 1), then reads on the reader thread.
  void subscribe_and_listen(std::uint32_t channel) {
    ws_.text(true);
    ws_.write(asio::buffer(Json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", channel}}}}}.dump()));
    reader_ = std::thread([this] {
      beast::flat_buffer buffer;
      for (;;) {
        beast::error_code ec;
        ws_.read(buffer, ec);
        if (ec) return;
        if (ws_.got_text()) {
          std::lock_guard lock(mutex_);
          texts_.push_back(Json::parse(beast::buffers_to_string(buffer.data())));
          arrived_.notify_all();
        }
        buffer.consume(buffer.size());
      }
    });
  }

  /// The id of channel `topic` while it is advertised (not unadvertised since), else -1.
  std::int64_t advertised_id(const std::string& topic) {
    std::lock_guard lock(mutex_);
    std::int64_t id = -1;
    for (const Json& m : texts_) {
      if (m.at("op") == "advertise") {
        for (const Json& c : m.at("channels"))
          if (c.at("topic") == topic) id = c.at("id").get<std::int64_t>();
      } else if (m.at("op") == "unadvertise") {
        for (const Json& gone : m.at("channelIds"))
          if (gone.get<std::int64_t>() == id) id = -1;
      }
    }
    return id;
  }
  /// Whether channel `id` was unadvertised (waits at most `timeout`).
  bool wait_unadvertised(std::int64_t id, std::chrono::milliseconds timeout = kTimeout) {
    return wait(
        [&](const Json& m) {
          if (m.at("op") != "unadvertise") return false;
          const auto& ids = m.at("channelIds");
          return std::find(ids.begin(), ids.end(), Json(id)) != ids.end();
        },
        timeout);
  }
  /// Every topic advertised so far.
  std::vector<std::string> advertised_topics() {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const Json& m : texts_)
      if (m.at("op") == "advertise")
        for (const Json& c : m.at("channels")) out.push_back(c.at("topic").get<std::string>());
    return out;
  }

 private:
  Json read_text() {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    return Json::parse(beast::buffers_to_string(buffer.data()));
  }
  bool wait(const std::function<bool(const Json&)>& found, std::chrono::milliseconds timeout = kTimeout) {
    std::unique_lock lock(mutex_);
    return arrived_.wait_for(lock, timeout, [&] {
      return std::any_of(texts_.begin(), texts_.end(), [&](const Json& m) { return found(m); });
    });
  }

  asio::io_context ioc_;
  websocket::stream<tcp::socket> ws_{ioc_};
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<Json> texts_;
};

BodyName name_of(const std::string& body) {
  BodyName n{};
  std::memcpy(n.data, body.data(), body.size());
  return n;
}

class FoxgloveServer : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }
  void TearDown() override {
    gate_.open();
    server_->stop();  // closes the client's connection: its reader ends
    client_.reset();
  }

  /// A server with a ring of two updates, the gate channel (id 0) and "/<body>/test" channels, and
  /// a client subscribed to the gate.
  void start(fox::ServerOptions options) {
    options.bind = "127.0.0.1";
    options.port = 0;
    options.ring_capacity = 2;
    server_ = std::make_unique<fox::Server>(
        options, std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()));
    server_->add_channel(std::make_unique<GateChannel>(gate_));
    server_->add_body_channels(std::make_unique<PerBody>());
    server_->start([] {});
    client_ = std::make_unique<Client>(server_->port());
    client_->subscribe_and_listen(0);
    // arm's updates pass the gate once the server has taken the subscription; by then it has also
    // asked for the catch-up a new client and a new subscriber get, which is let go here: from now
    // on the sink wants one only when the server itself asks (wait_for_catch_up_request()).
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (gate_.entered() == 0 && std::chrono::steady_clock::now() < deadline) {
      publish("arm");
      std::this_thread::sleep_for(5ms);
    }
    ASSERT_GT(gate_.entered(), 0) << "the subscription to the gate was never taken";
    sink().begin_catch_up(PoseSink::CatchUpFor::NewReaders);
    ASSERT_FALSE(sink().wants_catch_up());
  }

  PoseSink& sink() { return server_->sink(); }
  /// One pose update of `body` (the server learns of a body from its updates).
  void publish(const std::string& body) {
    const BodyName name = name_of(body);
    const Pose pose{};
    sink().publish(PoseUpdate{name, ++stamp_ns_, static_cast<std::uint64_t>(stamp_ns_), pose});
  }
  /// Publishes `body` until its channel is advertised (the first updates may come before the
  /// server has taken the client's subscription); the channel's id.
  std::int64_t advertise(const std::string& body) {
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    std::int64_t id = -1;
    while (id < 0 && std::chrono::steady_clock::now() < deadline) {
      publish(body);
      id = wait_for_topic("/" + body + "/test", 50ms);
    }
    return id;
  }
  /// The server thread held at the gate by an update of `body`, with the ring then filled by
  /// updates of `fill` (two: its capacity); a further update is dropped.
  void hold_with_full_ring(const std::string& body, const std::vector<std::string>& fill) {
    ASSERT_EQ(fill.size(), 2u);
    gate_.close();
    const int before = gate_.entered();
    publish(body);
    ASSERT_TRUE(gate_.wait_entered(before + 1)) << "the server thread never reached the gate";
    for (const std::string& b : fill) publish(b);
    const std::uint64_t dropped = server_->updates_dropped();
    publish(fill.back());
    ASSERT_EQ(server_->updates_dropped(), dropped + 1) << "the ring is not full";
  }
  /// arm, with its channel advertised, leaves (`how`) while the ring is full of its updates; then
  /// the server thread goes on. arm's channel id.
  std::int64_t leave_with_full_ring(Leave how) {
    const std::int64_t id = advertise("arm");
    EXPECT_GE(id, 0);
    hold_with_full_ring("arm", {"arm", "arm"});
    sink().forget(name_of("arm"), how);
    gate_.open();
    return id;
  }
  /// Waits until the server has taken everything before now: a new body's channel is advertised.
  void sync() { ASSERT_GE(advertise("sync" + std::to_string(++syncs_)), 0); }
  /// The id of channel `topic` once it is advertised (-1 after `timeout`).
  std::int64_t wait_for_topic(const std::string& topic, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const std::int64_t id = client_->advertised_id(topic); id >= 0) return id;
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      std::this_thread::sleep_for(5ms);
    }
  }
  bool ever_advertised(const std::string& topic) {
    const auto topics = client_->advertised_topics();
    return std::find(topics.begin(), topics.end(), topic) != topics.end();
  }
  bool wait_for_catch_up_request() {
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!sink().wants_catch_up() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
    return sink().wants_catch_up();
  }
  /// What the main loop's catch-up does when the sink asks for one: every live body's latest pose.
  void catch_up(const std::vector<std::string>& live) {
    ASSERT_TRUE(wait_for_catch_up_request()) << "the server asked for no catch-up";
    sink().begin_catch_up(PoseSink::CatchUpFor::NewReaders);
    const Pose pose{};
    for (const std::string& body : live) {
      const BodyName name = name_of(body);
      sink().catch_up(PoseUpdate{name, stamp_ns_, static_cast<std::uint64_t>(stamp_ns_), pose});
    }
  }
  bool wait_for_gauge(const std::atomic<std::uint32_t>& gauge, std::uint32_t value) {
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (gauge.load() != value && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
    return gauge.load() == value;
  }

  Gate gate_;
  std::unique_ptr<fox::Server> server_;
  std::unique_ptr<Client> client_;
  std::int64_t stamp_ns_ = 0;
  int syncs_ = 0;
};

TEST_F(FoxgloveServer, ALeaveThatFindsTheRingFullStillUnadvertisesTheBodysChannels) {
  const std::int64_t id = leave_with_full_ring(Leave::Gone);
  EXPECT_TRUE(client_->wait_unadvertised(id)) << "the leave was lost: /arm/test stays advertised";
  EXPECT_TRUE(wait_for_gauge(server_->stats().body_channels, 0));
}

TEST_F(FoxgloveServer, ABodyBackAfterSuchALeaveGetsItsChannelsAgain) {
  const std::int64_t id = leave_with_full_ring(Leave::Moved);
  ASSERT_TRUE(client_->wait_unadvertised(id));
  // Its updates from before it left, still in the ring then, made no channels (they would stay).
  sync();
  EXPECT_EQ(server_->stats().body_channels.load(), 1u) << "only sync1 has channels";
  // It comes back: channels again.
  const std::int64_t again = advertise("arm");
  EXPECT_GE(again, 0);
  EXPECT_NE(again, id);
  EXPECT_TRUE(wait_for_gauge(server_->stats().body_channels, 2));
}

TEST_F(FoxgloveServer, ABodyWhoseFirstUpdateWaitsInAFullRingWhenItLeavesGetsNoChannels) {
  ASSERT_GE(advertise("arm"), 0);
  hold_with_full_ring("arm", {"probe", "arm"});
  sink().forget(name_of("probe"), Leave::Gone);
  gate_.open();
  // The updates before the leave made no channels; the server asks for a catch-up instead, so that
  // a live body among them gets its channels at once: here only arm is live (and has them).
  catch_up({"arm"});
  sync();
  EXPECT_FALSE(ever_advertised("/probe/test")) << "probe left, yet got channels";
  EXPECT_EQ(server_->stats().body_channels.load(), 2u) << "arm and sync1";
}

TEST_F(FoxgloveServer, ALiveBodyFirstSeenBeforeSuchALeaveGetsItsChannelsFromTheCatchUp) {
  ASSERT_GE(advertise("arm"), 0);
  hold_with_full_ring("arm", {"tool", "arm"});
  sink().forget(name_of("never_seen"), Leave::Gone);  // a body the server had no update of
  gate_.open();
  catch_up({"arm", "tool"});
  EXPECT_GE(wait_for_topic("/tool/test", kTimeout), 0) << "tool is live and idle: the catch-up gives its channels";
}

TEST_F(FoxgloveServer, ABodyOverTheChannelCapThatLeavesWithTheRingFullIsNoLongerCounted) {
  TearDown();
  fox::ServerOptions options;
  options.max_body_channels = 1;
  start(options);
  ASSERT_GE(advertise("arm"), 0);
  publish("extra");  // over the cap: no channels, counted
  ASSERT_TRUE(wait_for_gauge(server_->stats().bodies_over_cap, 1));
  hold_with_full_ring("arm", {"arm", "arm"});
  sink().forget(name_of("extra"), Leave::Gone);
  gate_.open();
  EXPECT_TRUE(wait_for_gauge(server_->stats().bodies_over_cap, 0));
  EXPECT_EQ(server_->stats().body_channels.load(), 1u);
}

TEST_F(FoxgloveServer, ALeaveWithRoomInTheRingUnadvertisesInOrder) {
  const std::int64_t id = advertise("arm");
  ASSERT_GE(id, 0);
  sink().forget(name_of("arm"), Leave::Gone);
  EXPECT_TRUE(client_->wait_unadvertised(id));
  EXPECT_FALSE(sink().wants_catch_up()) << "nothing was put off";
}

}  // namespace
