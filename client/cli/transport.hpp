#pragma once
/// @file cli/transport.hpp
/// The seam between the CLI's streaming subcommands (send, echo, demo) and a transport. Each
/// subcommand talks to a TwistOutput or a PoseInput; open_*() picks the implementation named by
/// --transport: "dds" here, "lcm" in cli/lcm_transport.cpp.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "dds/qos.hpp"
#include "dds/topics.hpp"
#include "dualpose/integrator.hpp"
#include "dualpose/pose.hpp"
#include "json/json_fwd.hpp"
#include "wire/limits.hpp"

namespace dualpose::cli {

/// --transport, --domain, --prefix, --lcm-url.
struct TransportOptions {
  std::string transport = "dds";
  std::optional<std::uint32_t> domain;  ///< nullopt: CYCLONEDDS_URI's domain, else 0
  std::string prefix{wire::kDefaultTopicPrefix};
  std::string lcm_url{wire::kDefaultLcmUrl};  ///< --lcm-url, for --transport lcm (cli/lcm_transport.hpp)
};
void add_transport_options(CLI::App& sub, TransportOptions& options);
/// --domain alone (`demo` passes it on to its children).
CLI::Option* add_domain_option(CLI::App& sub, std::optional<std::uint32_t>& domain);

/// How long a sender's writes waited for room in the writer's history: a reliable reader that does
/// not acknowledge holds it full (a dead one until the peers drop its participant, at its lease).
struct WriteStalls {
  std::chrono::nanoseconds longest{0};  ///< the longest publish() call, its retries included
  /// publish() calls that found the history full past the reliability's max blocking time, and
  /// their time in all: the stall (a throttled writer's retry often gets through, and its next write
  /// waits again, so no one write is long).
  std::uint64_t retried_writes = 0;
  std::chrono::nanoseconds retried_time{0};
};

/// Where `send` writes twist samples.
class TwistOutput {
 public:
  virtual ~TwistOutput() = default;
  /// Throws std::invalid_argument for a bad body name, std::runtime_error if the write fails. A
  /// write that finds the writer's history full waits for room (until a stop is requested).
  virtual void publish(std::string_view body, const TwistSample& sample) = 0;
  virtual std::int32_t matched_readers() const = 0;
  virtual bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const = 0;
  /// Waits until every matched reader acknowledged every sample (DDS: a reader behind, e.g. a
  /// restarted dualposed replaying, would otherwise lose what is in flight when the writer goes).
  virtual bool wait_for_acks(std::chrono::nanoseconds timeout) { return timeout.count() >= 0; }
  /// The writes' waits so far; nullopt where the transport never waits (LCM).
  virtual std::optional<WriteStalls> write_stalls() const { return std::nullopt; }
};
/// `depth`: the writer's keep-last depth per body; `durability`: whether a (re)joining reader gets
/// those samples; `history`: keep-last `depth`, or keep-all (DDS only).
std::unique_ptr<TwistOutput> open_twist_output(const TransportOptions& options, std::int32_t depth,
                                               dds::Durability durability = dds::Durability::TransientLocal,
                                               dds::History history = dds::History::KeepLast);

/// One received pose, transport-neutral: the header and the value in its docs/protocol.md §JSON forms
/// JSON form, made by the client/json codec from the core value rebuilt from the wire message.
// clang-tidy sees a bad_alloc escape from the implicit members: nlohmann::json's noexcept
// destructor may allocate (it moves nested values onto a std::vector before freeing them).
struct ReceivedPose {  // NOLINT(bugprone-exception-escape)
  std::string body;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  int order = 0;             ///< rodrigues: the order n (a key); 0 for the other kinds
  std::optional<Pose> pose;  ///< the pose itself, where the parameterization determines it
  json::Json value;
};

/// Where `echo` reads poses of one parameterization.
class PoseInput {
 public:
  virtual ~PoseInput() = default;
  /// The next pose, waiting at most `timeout`.
  virtual std::optional<ReceivedPose> wait(std::chrono::nanoseconds timeout) = 0;
  virtual std::int32_t matched_writers() const = 0;
};
std::unique_ptr<PoseInput> open_pose_input(const TransportOptions& options, wire::PoseKind kind);

}  // namespace dualpose::cli
