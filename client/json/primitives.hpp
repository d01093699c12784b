#pragma once
/// @file json/primitives.hpp
/// Building blocks shared by the pose and twist codecs: finite numbers, fixed-length arrays,
/// 3-vectors, quaternions and dual vectors, read with errors that name the field.
///
/// Every reader takes `where`, the path of the value in the input (used only in messages).

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/dual_vector.hpp"
#include "json/json_fwd.hpp"

namespace dualpose::json {

/// `where` + "." + key (or key alone at the top level).
std::string field_path(std::string_view where, std::string_view key);

/// Throws InputError("<where>: <message>").
[[noreturn]] void fail(std::string_view where, const std::string& message);

/// The member `key` of an object; throws if `object` is not an object or lacks the key.
const Json& member(const Json& object, std::string_view key, std::string_view where);
/// The member `key` or nullptr when absent.
const Json* optional_member(const Json& object, std::string_view key);
/// Throws unless `object` is an object whose keys are all in `allowed`.
void expect_keys(const Json& object, std::initializer_list<std::string_view> allowed, std::string_view where);

/// A finite number (integers accepted).
double read_number(const Json& value, std::string_view where);
/// An integer-valued number in [lo, hi] (3 and 3.0 both accepted; a fraction- or exponent-written
/// integer only up to 2^53, where doubles stop being exact).
long long read_integer(const Json& value, long long lo, long long hi, std::string_view where);
/// An integer >= 0 up to 2^64 - 1.
std::uint64_t read_unsigned(const Json& value, std::string_view where);
/// A string.
std::string read_string(const Json& value, std::string_view where);
/// A boolean.
bool read_bool(const Json& value, std::string_view where);

/// An array of exactly N finite numbers.
template <std::size_t N>
std::array<double, N> read_array(const Json& value, std::string_view where);
extern template std::array<double, 3> read_array<3>(const Json&, std::string_view);
extern template std::array<double, 4> read_array<4>(const Json&, std::string_view);
extern template std::array<double, 9> read_array<9>(const Json&, std::string_view);
extern template std::array<double, 16> read_array<16>(const Json&, std::string_view);

Eigen::Vector3d read_vector3(const Json& value, std::string_view where);
/// A quaternion [w, x, y, z] as given (not normalized).
Eigen::Quaterniond read_quaternion(const Json& value, std::string_view where);
/// A 3x3 matrix from 9 numbers, row-major.
Eigen::Matrix3d read_matrix3(const Json& value, std::string_view where);
/// {"primal":[3],"dual":[3]}.
DualVector read_dual_vector(const Json& value, std::string_view where);

Json write_vector3(const Eigen::Vector3d& v);
/// [w, x, y, z].
Json write_quaternion(const Eigen::Quaterniond& q);
/// 9 numbers, row-major.
Json write_matrix3(const Eigen::Matrix3d& m);
/// {"primal":[3],"dual":[3]}.
Json write_dual_vector(const DualVector& v);

}  // namespace dualpose::json
