#pragma once
/// @file wire/limits.hpp
/// The limits and defaults every transport, the CLI and the service share: one home for each, so
/// that a client and the service can never disagree on them.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace dualpose::wire {

/// The longest body (or service instance) name, in bytes. The IDL says string<63> (a char[64]
/// with its NUL on DDS; dds/topics.hpp checks the generated types against it); LCM and the JSON
/// forms apply the same bound after decoding.
inline constexpr std::size_t kMaxNameBytes = 63;

/// The largest DDS domain id: Cyclone's RTPS port mapping has room for 0..232.
inline constexpr std::uint32_t kMaxDomainId = 232;

/// Prepended verbatim to every DDS topic name (<prefix>twist, <prefix>pose/<kind>, <prefix>status).
inline constexpr std::string_view kDefaultTopicPrefix = "dualpose/";

/// The LCM URL of the contract: multicast on LCM's default group; ttl=0 keeps every packet on
/// this host.
inline constexpr std::string_view kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

}  // namespace dualpose::wire
