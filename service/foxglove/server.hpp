#pragma once
// dualposed's Foxglove WebSocket server (docs/foxglove.md): protocol foxglove.websocket.v1 (protocol.hpp)
// and, on the same port, plain HTTP for the web view (GET / and its modules, compiled in).
//
//   receive path --Server::sink(): copy into a PoseRing, wake--> server thread
//   server thread: takes the updates in batches, each subscribed channel encodes a batch once,
//                  every subscribed client gets the shared payload behind its own 13-byte header
//
// The receive path never waits for the server: with no pose subscription the sink does nothing;
// otherwise it copies the update into a fixed ring (a full ring drops it, counted) and writes an
// eventfd at most once per batch. A body's leave is never dropped: one that finds the ring full is
// marked on the server's record of the body instead (server.cpp, "Bodies and their leaves"). Every client has a bounded
// queue of Message Data frames: when a client does not read (slow, stalled, gone without closing) its oldest frame is
// dropped, counted per client and in total, and logged once per drop_log_interval_s; other clients and the DDS path are
// not affected. One thread (Boost.Asio's io_context) runs every socket.
#include "foxglove/channel.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pose_ring.hpp"
#include "pipeline/pose_sink.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace dualpose::service::foxglove {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 8765;             ///< 0: any free port (Server::port() tells which)
  std::size_t client_queue = 1024;       ///< Message Data frames waiting per client; then the oldest is dropped
  std::size_t ring_capacity = 16384;     ///< pose updates in flight from the receive path (~150 B each)
  std::size_t max_batch = 4096;          ///< updates encoded in one go (the server thread then serves sockets)
  std::size_t max_body_channels = 1024;  ///< bodies with channels of their own (BodyChannels); later ones get none
  std::string name = "dualposed";        ///< serverInfo name
  double drop_log_interval_s = 1.0;      ///< at most one drop summary line per interval
};

/// Relaxed atomics, readable from any thread.
struct ServerStats {
  std::atomic<std::uint32_t> clients{0};           ///< open WebSocket connections
  std::atomic<std::uint64_t> connections{0};       ///< accepted WebSocket connections so far
  std::atomic<std::uint64_t> messages_sent{0};     ///< Message Data frames written
  std::atomic<std::uint64_t> messages_dropped{0};  ///< frames dropped from full client queues
  std::atomic<std::uint64_t> encode_failures{0};   ///< batches a channel failed to encode
  std::atomic<std::uint64_t> http_requests{0};     ///< plain HTTP requests answered
  std::atomic<std::uint32_t> body_channels{0};     ///< bodies whose own channels are advertised now
  std::atomic<std::uint32_t> bodies_over_cap{0};   ///< bodies seen without channels of their own (max_body_channels)
};

class Server {
 public:
  /// Binds and listens on options.bind:options.port; throws std::runtime_error naming the address
  /// when it cannot. No thread yet: add_channel(), then start().
  Server(ServerOptions options, std::shared_ptr<spdlog::logger> log);
  /// stop().
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Registers a channel; advertised to every client in the order added. Before start() only.
  void add_channel(std::unique_ptr<Channel> channel);
  /// Registers a factory of per-body channels, before start() only. From then on, while a client is
  /// connected, every pose update reaches the server thread (to learn of new bodies), and a body
  /// that leaves this instance (PoseSink::forget) has its channels unadvertised.
  void add_body_channels(std::unique_ptr<BodyChannels> factory);
  /// Starts the server thread. When a client subscribes to a pose channel, sink() wants a catch-up
  /// (PoseSink::wants_catch_up) and `wake_main_loop` is called on that thread: the service then
  /// hands the latest pose of every body to the sink, so a new subscriber sees every body at once.
  /// The channels of one body do not repeat a catch-up's pose to their subscribers, they send a new
  /// subscriber the last update they had.
  void start(std::function<void()> wake_main_loop);
  /// Closes every connection and joins the thread. Idempotent.
  void stop() noexcept;

  /// The pipeline's side: copies each update into the ring while any client subscribes to a pose
  /// channel. Must outlive the pipeline's use of it.
  PoseSink& sink() noexcept;
  /// The status the service just published, with its counters (from the status loop's thread):
  /// encoded on the server thread for the status channels, with the server's counters.
  void publish_status(const StatusReport& status) noexcept;
  /// The server's counters, by name (docs/protocol.md §Counters).
  void add_counters(Counters& counters) const;

  std::uint16_t port() const noexcept;
  /// "ws://<bind>:<port>" and "http://<bind>:<port>/" as a user types them.
  std::string websocket_url() const;
  std::string page_url() const;
  const ServerStats& stats() const noexcept;
  std::uint64_t updates_dropped() const noexcept;

  class Impl;  // server.cpp: Boost.Beast stays out of this header

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace dualpose::service::foxglove
