#pragma once
/// @file wire/pose_kinds.hpp
/// The pose parameterizations the service publishes, one table for every transport: their names
/// (docs/protocol.md §JSON forms; the DDS topic <prefix>pose/<name>, the LCM channel DUALPOSE_POSE_<NAME>),
/// the values a pose is published as for each, and the compile-time iteration that lets a
/// transport keep one writer (or message) per kind without listing the kinds again.

#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <type_traits>
#include <utility>

#include "dualpose/cayley.hpp"
#include "dualpose/enum_names.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/screw.hpp"

namespace dualpose {
namespace wire {
/// The pose parameterizations published on `<prefix>pose/<name>` (DDS) and DUALPOSE_POSE_* (LCM).
enum class PoseKind : std::uint8_t { DualQuaternion, DualTensor, PositionQuaternion, Rodrigues, Screw };
}  // namespace wire

template <>
struct EnumTable<wire::PoseKind> {
  static constexpr std::array<EnumEntry<wire::PoseKind>, 5> entries{{
      {wire::PoseKind::DualQuaternion, "dual_quaternion", "the unit dual quaternion, canonical (real w >= 0)"},
      {wire::PoseKind::DualTensor, "dual_tensor", "the orthogonal dual tensor, row-major"},
      {wire::PoseKind::PositionQuaternion, "position_quaternion", "position and unit quaternion"},
      {wire::PoseKind::Rodrigues, "rodrigues", "the Rodrigues vector of each configured order n, branch 0"},
      {wire::PoseKind::Screw, "screw", "angle, displacement, axis, point and pitch"},
  }};
};

namespace wire {

inline const char* to_string(PoseKind k) noexcept { return enum_name(k); }
inline constexpr std::array<PoseKind, kEnumCount<PoseKind>> kAllPoseKinds = enum_values<PoseKind>();

/// A set of kinds, one bit each.
using PoseKindMask = std::uint32_t;
constexpr PoseKindMask bit(PoseKind k) noexcept { return PoseKindMask{1} << static_cast<unsigned>(k); }
inline constexpr PoseKindMask kAllPoseKindsMask = (PoseKindMask{1} << kEnumCount<PoseKind>)-1;
/// The set of `kinds`.
template <class Range>
constexpr PoseKindMask mask_of(const Range& kinds) noexcept {
  PoseKindMask m = 0;
  for (PoseKind k : kinds) m |= bit(k);
  return m;
}

/// A kind as a type, for the compile-time iteration below.
template <PoseKind K>
using PoseKindConstant = std::integral_constant<PoseKind, K>;

/// Calls f(PoseKindConstant<K>{}) for every kind K, in order.
template <class F>
constexpr void for_each_pose_kind(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) { (f(PoseKindConstant<static_cast<PoseKind>(I)>{}), ...); }
  (std::make_index_sequence<kEnumCount<PoseKind>>{});
}

/// f(PoseKindConstant<kind>{}) for a kind known at run time; every call must return the same type.
template <class F>
decltype(auto) visit_pose_kind(PoseKind kind, F&& f) {
  using Result = decltype(f(PoseKindConstant<PoseKind::DualQuaternion>{}));
  return [&]<std::size_t... I>(std::index_sequence<I...>)->Result {
    using Call = Result (*)(F&);
    static constexpr Call calls[] = {[](F& g) -> Result { return g(PoseKindConstant<static_cast<PoseKind>(I)>{}); }...};
    return calls[static_cast<std::size_t>(kind) < sizeof...(I) ? static_cast<std::size_t>(kind) : 0](f);
  }
  (std::make_index_sequence<kEnumCount<PoseKind>>{});
}

/// One `Slot<K>` per kind K (a transport's writer or reusable message for each kind).
template <template <PoseKind> class Slot>
class PerPoseKind {
 public:
  template <PoseKind K>
  Slot<K>& get() noexcept {
    return std::get<static_cast<std::size_t>(K)>(slots_);
  }
  template <PoseKind K>
  const Slot<K>& get() const noexcept {
    return std::get<static_cast<std::size_t>(K)>(slots_);
  }

 private:
  template <std::size_t... I>
  static std::tuple<Slot<static_cast<PoseKind>(I)>...> make(std::index_sequence<I...>);
  decltype(make(std::make_index_sequence<kEnumCount<PoseKind>>{})) slots_;
};

/// The Cayley orders n whose Rodrigues vectors are published by default (dds.rodrigues_orders).
inline constexpr std::array<int, 2> kDefaultRodriguesOrders{1, 2};

/// Calls f(value) for each value a pose is published as on kind K: the pose itself for the kinds
/// that are the pose in another form, one RodriguesVector (branch 0) per order of `orders`, in
/// order, for rodrigues, and the pose's Screw for screw. Every transport publishes exactly these.
template <PoseKind K, class F>
void for_each_published_value(const Pose& pose, std::span<const CayleyOrder* const> orders, F&& f) {
  if constexpr (K == PoseKind::Rodrigues) {
    for (const CayleyOrder* order : orders) f(rodrigues(pose, *order));
  } else if constexpr (K == PoseKind::Screw) {
    f(screw(pose));
  } else {
    f(pose);
  }
}

}  // namespace wire
}  // namespace dualpose
