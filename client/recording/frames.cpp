#include "recording/frames.hpp"

#include "dds/convert.hpp"
#include "json/json_fwd.hpp"
#include "json/pose_schema.hpp"
#include "recording/cdr.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <type_traits>

namespace dualpose::recording {

namespace {

/// A JSON string: ASCII text escaped by hand; anything else (UTF-8, or bytes that are not) by
/// the JSON library, which replaces what is not valid UTF-8.
void append_string(std::string& out, std::string_view s) {
  for (const char c : s)
    if (static_cast<unsigned char>(c) >= 0x80) {
      out += json::Json(std::string(s)).dump(-1, ' ', false, json::Json::error_handler_t::replace);
      return;
    }
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  out += '"';
}

/// The shortest text that reads back as exactly `v` (std::to_chars), as the JSON library writes it.
template <class T>
void append_number(std::string& out, T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) return void(out += "null");  // as the JSON library writes NaN and Inf
  }
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, v);
  out.append(text, end);
}

}  // namespace

std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const double (&translation)[3], const double (&rotation_wxyz)[4]) {
  // Written directly rather than through a JSON value: one message per pose update, on the
  // recorder's writer thread, where a document tree cost more than everything else together.
  constexpr std::int64_t kNs = 1000000000;
  std::int64_t sec = stamp_ns / kNs, nsec = stamp_ns % kNs;
  if (nsec < 0) nsec += kNs, --sec;  // as json::time_to_json: nsec is never negative
  std::string out;
  out.reserve(256);
  out += R"({"transforms":[{"timestamp":{"sec":)";
  append_number(out, sec);
  out += R"(,"nsec":)";
  append_number(out, nsec);
  out += R"(},"parent_frame_id":)";
  append_string(out, world);
  out += R"(,"child_frame_id":)";
  append_string(out, body);
  const char* const names[] = {
      R"(,"translation":{"x":)", R"(,"y":)", R"(,"z":)", R"(},"rotation":{"x":)", R"(,"y":)", R"(,"z":)", R"(,"w":)"};
  const double values[] = {translation[0],   translation[1],   translation[2],  rotation_wxyz[1],
                           rotation_wxyz[2], rotation_wxyz[3], rotation_wxyz[0]};
  for (std::size_t i = 0; i < std::size(values); ++i) {
    out += names[i];
    append_number(out, values[i]);
  }
  out += "}}]}";
  return out;
}

std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const Pose& pose) {
  const Eigen::Vector3d p = pose.position();
  const Eigen::Quaterniond q = pose.rotation();
  const double translation[3] = {p.x(), p.y(), p.z()};
  const double rotation[4] = {q.w(), q.x(), q.y(), q.z()};
  return frame_transforms_json(world, body, stamp_ns, translation, rotation);
}

template <>
std::string frames_of<dualpose_msg_PositionQuaternionPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_PositionQuaternionPose>(cdr);
  const double translation[3] = {m.position.x, m.position.y, m.position.z};
  const double rotation[4] = {m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z};
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, translation, rotation);
}

template <>
std::string frames_of<dualpose_msg_DualQuaternionPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_DualQuaternionPose>(cdr);
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, dds::to_pose(m));
}

template <>
std::string frames_of<dualpose_msg_DualTensorPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_DualTensorPose>(cdr);
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, dds::to_pose(m));
}

}  // namespace dualpose::recording
