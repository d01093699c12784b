#pragma once
// The seam between the pipeline and the transports: after each accepted sample the pipeline hands
// the body's pose to every sink (the DDS writers, the LCM bridge, the ROS 2 profile, the Foxglove
// server), and a catch-up (pipeline/catch_up.hpp) hands every body's latest pose to the sinks that
// got a new reader.
#include <dualpose/dual_vector.hpp>
#include <dualpose/integrator_steps.hpp>
#include <dualpose/pose.hpp>

#include "wire/limits.hpp"

#include <cstdint>
#include <cstring>
#include <string_view>

namespace dualpose::service {

/// A body name as on the wire: at most wire::kMaxNameBytes and a NUL, trivially copyable.
struct BodyName {
  char data[wire::kMaxNameBytes + 1];
  std::string_view view() const noexcept { return {data, ::strnlen(data, sizeof(data))}; }
};

/// A pose at a sample's stamp, with that sample's seq (docs/protocol.md §Integration). Valid only during
/// the publish() call.
struct PoseUpdate {
  const BodyName& body;
  std::int64_t stamp_ns;
  std::uint64_t seq;
  const Pose& pose;
  /// That sample's twist, in `frame` (the velocity at the stamp, for sinks that send one: ROS 2
  /// Odometry); null where the caller has none.
  const DualVector* twist = nullptr;
  Frame frame = Frame::Space;
};

/// Why a body leaves an instance's sinks.
enum class Leave : std::uint8_t {
  Gone,   ///< idle expiry: the body is gone; DDS pose instances are disposed (subscribers see NOT_ALIVE_DISPOSED)
  Moved,  ///< another instance publishes it now (shards): instances are unregistered, not disposed
};

struct PublishCount {
  std::uint32_t written = 0;  // messages handed to the transport
  std::uint32_t failed = 0;   // writes that returned an error
};

class PoseSink {
 public:
  virtual ~PoseSink() = default;
  /// Called on the receive thread, under the pipeline's lock: must not block, throw or allocate.
  /// A sink computes only the parameterizations it will actually send.
  virtual PublishCount publish(const PoseUpdate& update) noexcept = 0;
  /// The end of a burst of publish() calls (one listener call) at `now_ns` (steady clock), outside
  /// the pipeline's lock: a sink that batches its writes decides here when they go out.
  virtual void end_of_writes(std::int64_t now_ns) noexcept { (void)now_ns; }
  /// The body leaves this sink (under the pipeline's lock, like publish()): must not block or throw.
  /// A transport without per-body state (LCM) has nothing to do.
  virtual void forget(const BodyName& body, Leave how) noexcept {
    (void)body;
    (void)how;
  }
  /// Sends whatever the sink batched, now (after each chunk of a walk over the registry, outside
  /// the pipeline's lock, and at shutdown).
  virtual void flush() noexcept {}

  /// Readers joined this sink that have not seen every body (a DDS reader matched, a Foxglove
  /// client subscribed): the next catch-up is for it. Any thread; the sink wakes the main loop
  /// when this becomes true.
  virtual bool wants_catch_up() const noexcept { return false; }
  /// Why a catch-up runs for this sink.
  enum class CatchUpFor : std::uint8_t {
    NewReaders,  ///< the sink wants it (wants_catch_up())
    TakeOver,    ///< this instance has just begun to publish (a standby took over): everyone needs every body
  };
  /// A catch-up for this sink begins (main loop, outside the pipeline's lock): the sink fixes what
  /// its catch_up() calls send (the DDS sink: the kinds whose readers joined since the last one),
  /// and wants_catch_up() is false again until more readers join.
  virtual void begin_catch_up(CatchUpFor why) noexcept { (void)why; }
  /// A body's latest pose again, during a catch-up (under the pipeline's lock, as publish()): not a
  /// new sample, so a sink whose readers had it may skip them.
  virtual PublishCount catch_up(const PoseUpdate& update) noexcept { return publish(update); }
};

}  // namespace dualpose::service
