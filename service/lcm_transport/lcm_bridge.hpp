#pragma once
// The LCM bridge (docs/lcm.md; docs/protocol.md §LCM). Its own thread and its own lcm_t:
//   DUALPOSE_TWIST --decode (client/lcm)--> Pipeline::on_twist (the same integrators as DDS)
//   DUALPOSE_SET_POSE --decode--> Pipeline::on_set_pose
//   every pose update --LcmBridge::Sink: copy into a ring--> bridge thread --> DUALPOSE_POSE_* channels
//   the service's status, once a period --> DUALPOSE_STATUS and DUALPOSE_STATUS2
// The DDS side never waits for LCM: the sink only copies the update into a fixed ring (a full ring
// drops the update and counts it) and, when the bridge thread sleeps, writes one eventfd.
// On udpm:// the bridge thread reads DUALPOSE_TWIST from a socket of its own, filtered to that
// channel in the kernel (lcm_transport/lcm_udpm_input.hpp): a twist wakes one thread, the one that
// integrates it and sends its poses, and the poses it sends do not wake it. On any other provider
// liblcm receives (its own thread, then a pipe to the bridge thread).
// On udpm:// the poses of one drain of the ring leave together, one sendmmsg for up to 64
// datagrams, from a send socket of the bridge's own (lcm_transport/lcm_udpm_output.hpp); on any
// other provider, and for the status messages of the status loop, liblcm sends.
#include "lcm_transport/lcm_udpm_input.hpp"
#include "lcm_transport/lcm_udpm_output.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/pose_ring.hpp"
#include "pipeline/pose_sink.hpp"

#include "lcm/codec.hpp"
#include "lcm/convert.hpp"
#include "lcm/lcm_handle.hpp"
#include "lcm/subscriber.hpp"
#include "wire/pose_kinds.hpp"

#include <dualpose/cayley.hpp>

#include <spdlog/logger.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

struct dualpose_msg_ServiceStatus;
struct dualpose_msg_ServiceStatus2;
struct dualpose_msg_ServiceCounters;

namespace dualpose::service {

/// What the bridge needs of the service configuration.
struct LcmBridgeOptions {
  std::string url{wire::kDefaultLcmUrl};
  std::vector<wire::PoseKind> kinds{wire::kAllPoseKinds.begin(), wire::kAllPoseKinds.end()};  ///< published kinds
  std::vector<int> rodrigues_orders{
      wire::kDefaultRodriguesOrders.begin(),
      wire::kDefaultRodriguesOrders.end()};  ///< one rodrigues_pose_t per order, as on DDS
  std::size_t ring_capacity = 16384;         ///< pose updates in flight to the bridge thread (~150 B each)
  int twist_queue = 4096;  ///< the receive queue for DUALPOSE_TWIST: liblcm's (its default is 30), or the own socket's
  /// On udpm://, read DUALPOSE_TWIST from the bridge's own filtered socket; false lets liblcm
  /// receive, as on every other provider (the tests run both; from(): false when the environment
  /// has DUALPOSE_LCM_INPUT=liblcm).
  bool udpm_own_socket = true;
  /// On udpm://, send the poses in batches from the bridge's own socket; false lets liblcm send
  /// each (from(): false when the environment has DUALPOSE_LCM_OUTPUT=liblcm).
  bool udpm_own_output = true;
  std::int64_t reject_log_interval_ns = 1'000'000'000;  ///< at most one summary of refused messages per interval
};

/// The bridge's own counters (relaxed atomics; any thread may read them).
struct LcmBridgeCounters {
  std::atomic<std::uint64_t> messages_published{0};  ///< pose and status messages sent
  std::atomic<std::uint64_t> publish_failed{0};      ///< encode or send failures
  std::atomic<std::uint64_t> handler_errors{0};      ///< liblcm dispatch errors (lcm_handle < 0)
};

class LcmBridge {
 public:
  /// Opens the LCM instance; throws std::runtime_error naming the URL when liblcm cannot. No thread
  /// and no subscription yet: give sink() to the Pipeline, then start() with it.
  LcmBridge(LcmBridgeOptions options, std::shared_ptr<spdlog::logger> log);
  /// stop().
  ~LcmBridge();
  LcmBridge(const LcmBridge&) = delete;
  LcmBridge& operator=(const LcmBridge&) = delete;

  /// The pipeline's side: copies each update into the ring. Must outlive the pipeline's use of it.
  PoseSink& sink() noexcept { return sink_; }

  /// Subscribes to DUALPOSE_TWIST and starts the bridge thread, which feeds `pipeline` (it must
  /// outlive stop()). Throws std::runtime_error if liblcm refuses the subscription.
  void start(Pipeline& pipeline);

  /// Handles the twists already received, sends every pose left in the ring, unsubscribes and
  /// joins the thread. Call after the other twist sources stopped. Idempotent.
  void stop() noexcept;

  /// Publishes the service's status on DUALPOSE_STATUS from the calling thread (liblcm serialises
  /// publishing; the caller is the status loop, never the DDS receive thread).
  void publish_status(const lcm::StatusSample& status) noexcept;
  /// The same, from the DDS status message the service just wrote (so both carry the same numbers).
  void publish_status(const dualpose_msg_ServiceStatus& status) noexcept;
  /// The DDS status2 message on DUALPOSE_STATUS2 (service_status2_t, the same numbers).
  void publish_status(const dualpose_msg_ServiceStatus2& status) noexcept;
  /// The DDS counters message on DUALPOSE_COUNTERS (service_counters_t, the same numbers).
  void publish_counters(const dualpose_msg_ServiceCounters& counters) noexcept;
  /// The bridge's counters, by name (docs/protocol.md §Counters).
  void add_counters(Counters& counters) const;

  const std::string& url() const noexcept { return lcm_.url(); }
  std::uint64_t poses_dropped() const noexcept { return ring_.dropped(); }
  /// Messages on DUALPOSE_TWIST that did not decode, for one reason and in total (after stop(), the
  /// counts at stop()).
  std::uint64_t twists_refused(lcm::WireError why) const noexcept;
  std::uint64_t twists_refused() const noexcept;
  std::uint64_t twists_decoded() const noexcept;
  const LcmBridgeCounters& counters() const noexcept { return counters_; }

 private:
  /// One input channel: its decoder, whose counts outlive the input, and once start() opened it
  /// the input itself: on udpm:// a socket of its own filtered to the channel, on any other
  /// provider liblcm's subscription.
  template <class Msg>
  struct ChannelInput {
    /// The decoder's arguments: channel, handler, error handler.
    template <class... Args>
    explicit ChannelInput(Args&&... args) : decoder(std::forward<Args>(args)...) {}
    lcm::Decoder<Msg> decoder;
    std::optional<UdpmChannelInput> udpm;
    std::optional<lcm::Lcm::Subscription> liblcm;
    Msg oversized{};  // the verdict on the start of a message longer than a slot

    void open(lcm::Lcm& lcm, const std::optional<UdpmEndpoint>& endpoint, int queue);
    void close() noexcept {
      udpm.reset();
      liblcm.reset();
    }
    /// One message read from the udpm socket.
    void on_datagram(const UdpmChannelInput::Message& m);
  };
  class Sink final : public PoseSink {
   public:
    explicit Sink(LcmBridge& bridge) : bridge_(bridge) {}
    /// Returns nothing written: the bridge thread counts what it actually sends.
    PublishCount publish(const PoseUpdate& update) noexcept override;

   private:
    LcmBridge& bridge_;
  };

  void run() noexcept;
  /// Sends every pose in the ring.
  void drain() noexcept;
  /// Dispatches the messages waiting (at most `budget` of each input), draining the ring after each.
  void handle_pending(int budget) noexcept;
  /// One message of `input` read from its udpm socket, then the ring drained.
  template <class Msg>
  void on_datagram(ChannelInput<Msg>& input, const UdpmChannelInput::Message& m) noexcept;
  void send(const PoseRing::Entry& entry) noexcept;
  template <class Msg>
  void send_message(const Msg& msg) noexcept;
  /// Sends what the batch holds and counts what it sent.
  void flush_poses() noexcept;
  void count_sent(std::uint64_t sent, std::uint64_t failed) noexcept;
  void wake() noexcept;
  void report_refused(bool force) noexcept;

  LcmBridgeOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  wire::PoseKindMask kinds_;                // options_.kinds
  std::vector<const CayleyOrder*> orders_;  // the core's shared tables

  lcm::Lcm lcm_;
  std::optional<UdpmBatchSender> poses_out_;  // on udpm:// (udpm_own_output): the bridge thread's
  PoseRing ring_;
  Sink sink_{*this};
  LcmBridgeCounters counters_;
  Pipeline* pipeline_ = nullptr;
  ChannelInput<twist_t> twists_;                    // DUALPOSE_TWIST -> pipeline_->on_twist
  ChannelInput<dual_quaternion_pose_t> set_poses_;  // DUALPOSE_SET_POSE -> pipeline_->on_set_pose

  int wake_fd_ = -1;
  std::atomic<bool> sleeping_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;

  // The bridge thread's reusable messages, one per kind (string capacity kept), and encode buffer.
  wire::PerPoseKind<lcm::PoseMessage> messages_;
  lcm::EncodeBuffer buffer_{};

  // Status is published from the status loop's thread: its own message and buffer.
  std::mutex status_mutex_;
  service_status_t status_msg_{};
  service_status2_t status2_msg_{};
  service_counters_t counters_msg_{};
  std::vector<std::uint8_t> counters_buffer_;
  lcm::EncodeBuffer status_buffer_{};

  // The summaries of refused twists and dropped updates (bridge thread only).
  std::int64_t next_refused_log_ns_ = 0;
  std::uint64_t refused_logged_ = 0;
  std::uint64_t dropped_logged_ = 0;
  std::uint64_t send_failed_ = 0;  // datagrams the batch's socket refused
  std::uint64_t send_failed_logged_ = 0;
};

}  // namespace dualpose::service
