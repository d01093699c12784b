#pragma once
/// @file cli/lcm_transport.hpp
/// `--transport lcm` for the streaming subcommands (send, echo): the LCM implementations of the
/// cli/transport.hpp seam, over client/lcm. LCM has no discovery, so "matched" means "heard": a
/// twist output's readers are the dualposed instances heard on DUALPOSE_STATUS, a pose input's
/// writers those instances, or 1 once a pose arrived.

#include <memory>

#include <dualpose/dual_quaternion_pose_t.hpp>
#include <dualpose/dual_tensor_pose_t.hpp>
#include <dualpose/position_quaternion_pose_t.hpp>
#include <dualpose/rodrigues_pose_t.hpp>
#include <dualpose/screw_pose_t.hpp>

#include "cli/transport.hpp"

namespace dualpose::cli {

/// The LCM URL of TransportOptions::lcm_url (the default of docs/protocol.md §LCM), as an option.
void add_lcm_transport_options(CLI::App& sub, TransportOptions& options);

std::unique_ptr<TwistOutput> open_lcm_twist_output(const TransportOptions& options);
std::unique_ptr<PoseInput> open_lcm_pose_input(const TransportOptions& options, wire::PoseKind kind);

/// An LCM pose message as `echo` prints it: the header and the JSON value of docs/protocol.md §JSON forms, made
/// by the client/json codec from the core value rebuilt from the message (the published numbers,
/// bit for bit). Also used by the tests that decode lcm-logger logs.
ReceivedPose received(const dual_quaternion_pose_t& m);
ReceivedPose received(const dual_tensor_pose_t& m);
ReceivedPose received(const position_quaternion_pose_t& m);
ReceivedPose received(const rodrigues_pose_t& m);
ReceivedPose received(const screw_pose_t& m);

}  // namespace dualpose::cli
