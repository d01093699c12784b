#include "recording/cdr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

namespace dualpose::recording {

CdrError::CdrError(std::size_t offset, const std::string& what)
    : std::runtime_error("CDR byte " + std::to_string(offset) + ": " + what), offset_(offset) {}

namespace {
constexpr std::size_t kHeaderBytes = 4;
}  // namespace

CdrReader::CdrReader(std::span<const std::uint8_t> message) {
  if (message.size() < kHeaderBytes) throw CdrError(0, "shorter than the 4-byte encapsulation header");
  const unsigned id = static_cast<unsigned>(message[0]) << 8 | message[1];
  switch (id) {
    case 0x0000: little_ = false, max_align_ = 8; break;  // CDR_BE (XCDR1)
    case 0x0001: little_ = true, max_align_ = 8; break;   // CDR_LE (XCDR1)
    case 0x0006: little_ = false, max_align_ = 4; break;  // PLAIN_CDR2_BE (XCDR2, @final types)
    case 0x0007: little_ = true, max_align_ = 4; break;   // PLAIN_CDR2_LE
    default: throw CdrError(0, "encapsulation " + std::to_string(id) + " is not plain CDR (XCDR1 or XCDR2)");
  }
  body_ = message.subspan(kHeaderBytes);
}

const std::uint8_t* CdrReader::take(std::size_t n, std::size_t align) {
  align = std::min(align, max_align_);
  const std::size_t at = (pos_ + align - 1) / align * align;
  if (at > body_.size() || n > body_.size() - at)
    throw CdrError(kHeaderBytes + pos_, "the message ends before a " + std::to_string(n) + "-byte field");
  pos_ = at + n;
  return body_.data() + at;
}

namespace {
template <class T>
T load(const std::uint8_t* p, bool little) {
  T v;
  std::memcpy(&v, p, sizeof v);
  if (little != (std::endian::native == std::endian::little)) {
    auto bytes = std::bit_cast<std::array<std::uint8_t, sizeof(T)>>(v);
    std::reverse(bytes.begin(), bytes.end());
    v = std::bit_cast<T>(bytes);
  }
  return v;
}
}  // namespace

std::uint8_t CdrReader::u8() { return *take(1, 1); }

bool CdrReader::boolean() {
  const std::size_t at = kHeaderBytes + pos_;
  const std::uint8_t b = u8();
  if (b > 1) throw CdrError(at, "a boolean of " + std::to_string(b));
  return b == 1;
}

std::uint32_t CdrReader::u32() { return load<std::uint32_t>(take(4, 4), little_); }
std::uint64_t CdrReader::u64() { return load<std::uint64_t>(take(8, 8), little_); }
double CdrReader::f64() { return load<double>(take(8, 8), little_); }

std::string CdrReader::string(std::size_t max) {
  const std::size_t at = kHeaderBytes + pos_;
  const std::uint32_t length = u32();  // bytes, the terminating NUL included
  if (length == 0) throw CdrError(at, "a string of length 0 (CDR counts its NUL)");
  if (length - 1 > max) throw CdrError(at, "a string of " + std::to_string(length - 1) + " bytes, over its bound");
  const std::uint8_t* p = take(length, 1);
  if (p[length - 1] != 0) throw CdrError(at, "a string without its terminating NUL");
  if (std::memchr(p, 0, length - 1) != nullptr) throw CdrError(at, "a string with a NUL inside");
  return {reinterpret_cast<const char*>(p), length - 1};
}

void CdrReader::bounded_string(char* out, std::size_t capacity) {
  const std::string s = string(capacity - 1);
  std::memset(out, 0, capacity);
  std::memcpy(out, s.data(), s.size());
}

namespace {

void read(CdrReader& r, dualpose_msg_Vector3& v) { v.x = r.f64(), v.y = r.f64(), v.z = r.f64(); }
void read(CdrReader& r, dualpose_msg_DualVector3& v) { read(r, v.primal), read(r, v.dual); }
void read(CdrReader& r, dualpose_msg_Quaternion& q) { q.w = r.f64(), q.x = r.f64(), q.y = r.f64(), q.z = r.f64(); }
void read(CdrReader& r, dualpose_msg_DualQuaternion& q) { read(r, q.real), read(r, q.dual); }
template <class Msg>
void read_header(CdrReader& r, Msg& m) {
  r.bounded_string(m.body);
  m.stamp_ns = r.i64();
  m.seq = r.u64();
}

}  // namespace

template <>
dualpose_msg_Twist decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_Twist m{};
  read_header(r, m);
  m.frame = static_cast<dualpose_msg_Frame>(r.u32());  // checked where it is used (dds::to_core)
  read(r, m.velocity);
  return m;
}

template <>
dualpose_msg_DualQuaternionPose decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_DualQuaternionPose m{};
  read_header(r, m);
  read(r, m.pose);
  return m;
}

template <>
dualpose_msg_DualTensorPose decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_DualTensorPose m{};
  read_header(r, m);
  for (double& x : m.primal) x = r.f64();
  for (double& x : m.dual) x = r.f64();
  return m;
}

template <>
dualpose_msg_PositionQuaternionPose decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_PositionQuaternionPose m{};
  read_header(r, m);
  read(r, m.position);
  read(r, m.orientation);
  return m;
}

template <>
dualpose_msg_RodriguesPose decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_RodriguesPose m{};
  r.bounded_string(m.body);
  m.order = r.u8();
  m.stamp_ns = r.i64();
  m.seq = r.u64();
  m.branch = r.u8();
  m.singular = r.boolean();
  read(r, m.vector);
  return m;
}

template <>
dualpose_msg_ScrewPose decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_ScrewPose m{};
  read_header(r, m);
  m.angle = r.f64();
  m.displacement = r.f64();
  read(r, m.axis);
  read(r, m.point);
  m.pitch = r.f64();
  m.pure_translation = r.boolean();
  m.identity = r.boolean();
  return m;
}

namespace {
/// The members ServiceStatus and ServiceStatus2 share, in their order.
template <class Msg>
void read_status(CdrReader& r, Msg& m) {
  r.bounded_string(m.instance);
  m.stamp_ns = r.i64();
  m.bodies = r.u32();
  m.twists_received = r.u64();
  m.twists_rejected = r.u64();
  m.poses_published = r.u64();
  m.latency_p50_us = r.f64();
  m.latency_p99_us = r.f64();
}
}  // namespace

template <>
dualpose_msg_ServiceStatus decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_ServiceStatus m{};
  read_status(r, m);
  return m;
}

template <>
dualpose_msg_ServiceStatus2 decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_ServiceStatus2 m{};
  read_status(r, m);
  for (std::uint64_t* c : {&m.gap_resets, &m.session_restarts, &m.clock_resets, &m.reordered, &m.writer_replaced,
                           &m.set_pose_applied, &m.set_pose_rewound, &m.set_pose_too_old, &m.set_pose_rejected})
    *c = r.u64();
  return m;
}

template <>
dualpose_msg_BodyStateRecord decode(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  dualpose_msg_BodyStateRecord m{};
  read_header(r, m);
  m.length = r.u32();
  for (std::uint8_t& b : m.record) b = r.u8();
  return m;
}

RosTwistStamped decode_ros_twist_stamped(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  RosTwistStamped m;
  m.sec = r.i32();
  m.nanosec = r.u32();
  m.frame_id = r.string();
  for (double& x : m.linear) x = r.f64();
  for (double& x : m.angular) x = r.f64();
  return m;
}

}  // namespace dualpose::recording
