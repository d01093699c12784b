#pragma once
// What the pipeline benchmarks share (shard_bench.cpp, flight_recorder_bench.cpp): a sink that
// keeps the pose, in the transports' place, and a stream of twists round-robin over many bodies.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/pipeline.hpp"

namespace dualpose::bench {

struct KeepLast final : service::PoseSink {
  DualQuaternion last{};
  service::PublishCount publish(const service::PoseUpdate& u) noexcept override {
    last = u.pose.dual_quaternion();
    return {1, 0};
  }
};

/// "body-0" .. "body-<n-1>".
inline std::vector<std::string> body_names(int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back("body-" + std::to_string(i));
  return out;
}

/// Twist number k of the stream into `pipeline`: body k mod n, its seq k / n + 1, 10 ms apart, a
/// slowly turning twist; arrival k ns.
inline void push_round_robin(service::Pipeline& pipeline, const std::vector<std::string>& bodies, std::uint64_t k) {
  const std::string& body = bodies[k % bodies.size()];
  const std::uint64_t seq = k / bodies.size() + 1;
  const double t = 0.01 * static_cast<double>(seq);
  pipeline.on_twist(body,
                    TwistSample{static_cast<std::int64_t>(10'000'000 * seq), seq, Frame::Body,
                                DualVector{Eigen::Vector3d(0.3, std::cos(t), std::sin(t)), Eigen::Vector3d(1, 0, 0)}},
                    static_cast<std::int64_t>(k));
}

}  // namespace dualpose::bench
