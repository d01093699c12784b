#pragma once
// The seam between the body registry and the transports: after each accepted sample the
// pipeline hands the body's pose to every sink (the DDS writers; later the LCM bridge).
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
  /// A transport without per-body state (LCM, Foxglove) has nothing to do.
  virtual void forget(const BodyName& body, Leave how) noexcept {
    (void)body;
    (void)how;
  }
};

}  // namespace dualpose::service
