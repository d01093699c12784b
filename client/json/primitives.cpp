#include "json/primitives.hpp"

#include <cmath>
#include <cstdint>

namespace dualpose::json {

std::string field_path(std::string_view where, std::string_view key) {
  if (where.empty()) return std::string(key);
  std::string path(where);
  path += '.';
  path += key;
  return path;
}

void fail(std::string_view where, const std::string& message) {
  if (where.empty()) throw InputError(message);
  throw InputError(std::string(where) + ": " + message);
}

namespace {
/// 2^53: above it not every integer is a double, so a float-written integer is refused.
constexpr double kMaxExactInteger = 9007199254740992.0;

std::string index_path(std::string_view where, std::size_t i) {
  return std::string(where) + "[" + std::to_string(i) + "]";
}
void expect_object(const Json& object, std::string_view where) {
  if (!object.is_object()) fail(where, std::string("expected an object, got ") + object.type_name());
}
}  // namespace

const Json* optional_member(const Json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const Json& member(const Json& object, std::string_view key, std::string_view where) {
  expect_object(object, where);
  const Json* value = optional_member(object, key);
  if (!value) fail(where, "missing field \"" + std::string(key) + "\"");
  return *value;
}

void expect_keys(const Json& object, std::initializer_list<std::string_view> allowed, std::string_view where) {
  expect_object(object, where);
  for (const auto& item : object.items()) {
    bool known = false;
    for (std::string_view name : allowed) known = known || item.key() == name;
    if (!known) fail(where, "unknown field \"" + item.key() + "\"");
  }
}

double read_number(const Json& value, std::string_view where) {
  if (!value.is_number()) fail(where, std::string("expected a number, got ") + value.type_name());
  const double x = value.get<double>();
  if (!std::isfinite(x)) fail(where, "not a finite number");
  return x;
}

long long read_integer(const Json& value, long long lo, long long hi, std::string_view where) {
  const std::string range = "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  if (value.is_number_unsigned()) {
    const auto u = value.get<unsigned long long>();
    if (hi < 0 || u > static_cast<unsigned long long>(hi) || static_cast<long long>(u) < lo)
      fail(where, range + ", got " + value.dump());
    return static_cast<long long>(u);
  }
  if (value.is_number_integer()) {
    const auto n = value.get<long long>();
    if (n < lo || n > hi) fail(where, range + ", got " + value.dump());
    return n;
  }
  const double x = read_number(value, where);
  if (x != std::floor(x) || x < static_cast<double>(lo) || x > static_cast<double>(hi))
    fail(where, range + ", got " + value.dump());
  if (std::abs(x) > kMaxExactInteger)
    fail(where, "an integer this large must be written without a fraction or exponent");
  return static_cast<long long>(x);
}

std::uint64_t read_unsigned(const Json& value, std::string_view where) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer()) fail(where, "expected an integer >= 0, got " + value.dump());
  return static_cast<std::uint64_t>(read_integer(value, 0, static_cast<long long>(kMaxExactInteger), where));
}

std::string read_string(const Json& value, std::string_view where) {
  if (!value.is_string()) fail(where, std::string("expected a string, got ") + value.type_name());
  return value.get<std::string>();
}

bool read_bool(const Json& value, std::string_view where) {
  if (!value.is_boolean()) fail(where, std::string("expected true or false, got ") + value.type_name());
  return value.get<bool>();
}

template <std::size_t N>
std::array<double, N> read_array(const Json& value, std::string_view where) {
  if (!value.is_array() || value.size() != N)
    fail(where,
         "expected an array of " + std::to_string(N) + " numbers, got " +
             (value.is_array() ? "an array of " + std::to_string(value.size()) : std::string(value.type_name())));
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = read_number(value[i], index_path(where, i));
  return out;
}
template std::array<double, 3> read_array<3>(const Json&, std::string_view);
template std::array<double, 4> read_array<4>(const Json&, std::string_view);
template std::array<double, 9> read_array<9>(const Json&, std::string_view);
template std::array<double, 16> read_array<16>(const Json&, std::string_view);

Eigen::Vector3d read_vector3(const Json& value, std::string_view where) {
  const auto a = read_array<3>(value, where);
  return {a[0], a[1], a[2]};
}

Eigen::Quaterniond read_quaternion(const Json& value, std::string_view where) {
  const auto a = read_array<4>(value, where);
  return Eigen::Quaterniond(a[0], a[1], a[2], a[3]);
}

Eigen::Matrix3d read_matrix3(const Json& value, std::string_view where) {
  const auto a = read_array<9>(value, where);
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)];
  return m;
}

DualVector read_dual_vector(const Json& value, std::string_view where) {
  expect_keys(value, {"primal", "dual"}, where);
  return {read_vector3(member(value, "primal", where), field_path(where, "primal")),
          read_vector3(member(value, "dual", where), field_path(where, "dual"))};
}

Json write_vector3(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json write_quaternion(const Eigen::Quaterniond& q) { return Json::array({q.w(), q.x(), q.y(), q.z()}); }

Json write_matrix3(const Eigen::Matrix3d& m) {
  Json out = Json::array();
  for (int i = 0; i < 9; ++i) out.push_back(m(i / 3, i % 3));
  return out;
}

Json write_dual_vector(const DualVector& v) {
  return Json{{"primal", write_vector3(v.primal)}, {"dual", write_vector3(v.dual)}};
}

}  // namespace dualpose::json
