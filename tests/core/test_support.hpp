#pragma once
/// @file test_support.hpp
/// Shared helpers of the core test suite (one copy): seeded random poses, a relative/absolute
/// tolerance comparison that prints what differed, and a JSON-lines reader for tests/data/vectors.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "dualpose/dualpose.hpp"

namespace dualpose::test {

// ---- sizes -----------------------------------------------------------------------------------

/// Random cases per order (per property). At least 10^4 in Release (the acceptance criterion);
/// Debug (and the ASan/UBSan build, which is Debug) runs a tenth so the suite stays fast there.
#ifdef NDEBUG
inline constexpr int kRandomCases = 10000;
#else
inline constexpr int kRandomCases = 1000;
#endif
inline constexpr int kMaxTestedOrder = 8;

// ---- tolerances ------------------------------------------------------------------------------

/// |got - expected| <= max(abs, rel * scale) where scale is the largest |component| of the
/// expected object (or an explicit scale).
struct Tol {
  double rel = 1e-12;
  double abs = 1e-12;
};
/// The reference vectors' tolerance (vectors/README.md).
inline constexpr Tol kVectorTol{1e-9, 1e-12};
/// Round trips between parameterizations.
inline constexpr Tol kRoundTripTol{1e-12, 1e-12};

inline std::string fmt(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}
template <typename Derived>
std::string fmt(const Eigen::MatrixBase<Derived>& m) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> e = m;
  for (Eigen::Index i = 0; i < e.size(); ++i) os << (i ? ", " : "") << e.data()[i];
  os << "]";
  return os.str();
}
inline std::string fmt_pair(const std::string& a, const std::string& b) {
  std::ostringstream os;
  os << "{" << a << " + eps " << b << "}";
  return os.str();
}
inline std::string fmt(const DualVector& v) { return fmt_pair(fmt(v.primal), fmt(v.dual)); }
inline std::string fmt(const DualNumber& v) { return fmt_pair(fmt(v.re), fmt(v.du)); }
inline std::string fmt(const Eigen::Quaterniond& q) { return fmt(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())); }
inline std::string fmt(const DualQuaternion& q) { return fmt_pair(fmt(q.real), fmt(q.dual)); }

/// Scalar comparison: |got - expected| <= max(abs, rel * max(|expected|, scale)).
inline ::testing::AssertionResult near(double got, double expected, Tol tol = {}, double scale = 0.0) {
  const double bound = std::max(tol.abs, tol.rel * std::max(std::abs(expected), scale));
  const double err = std::abs(got - expected);
  if (std::isfinite(got) && err <= bound) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got " << fmt(got) << ", expected " << fmt(expected) << ", |error| "
                                       << fmt(err) << " > bound " << fmt(bound);
}

/// Matrix/vector comparison in the max norm, relative to the largest expected component (or scale).
template <typename A, typename B>
::testing::AssertionResult near(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<B>& expected, Tol tol = {},
                                double scale = 0.0) {
  if (got.rows() != expected.rows() || got.cols() != expected.cols())
    return ::testing::AssertionFailure() << "shape mismatch";
  const double mag = expected.size() ? expected.cwiseAbs().maxCoeff() : 0.0;
  const double bound = std::max(tol.abs, tol.rel * std::max(mag, scale));
  const double err = (got - expected).cwiseAbs().maxCoeff();
  if (got.allFinite() && err <= bound) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got " << fmt(got) << ", expected " << fmt(expected) << ", max |error| "
                                       << fmt(err) << " > bound " << fmt(bound);
}

/// Dual objects: primal and dual parts compared separately (they carry different units). The
/// dual part's scale is at least that of the primal part times `length` (e.g. |rho|), which is the
/// natural size of its rounding error.
/// Compares the primal and the dual parts of any dual object, each with near().
template <class Part>
::testing::AssertionResult near_parts(const Part& got_primal, const Part& expected_primal, const Part& got_dual,
                                      const Part& expected_dual, Tol tol, double scale) {
  auto p = near(got_primal, expected_primal, tol, scale);
  if (!p) return ::testing::AssertionFailure() << "primal: " << p.message();
  auto d = near(got_dual, expected_dual, tol, scale);
  if (!d) return ::testing::AssertionFailure() << "dual: " << d.message();
  return ::testing::AssertionSuccess();
}
inline ::testing::AssertionResult near(const DualNumber& got, const DualNumber& expected, Tol tol = {},
                                       double scale = 0.0) {
  return near_parts(got.re, expected.re, got.du, expected.du, tol, scale);
}
inline ::testing::AssertionResult near(const DualVector& got, const DualVector& expected, Tol tol = {},
                                       double scale = 0.0) {
  return near_parts(got.primal, expected.primal, got.dual, expected.dual, tol, scale);
}
inline ::testing::AssertionResult near(const DualTensor& got, const DualTensor& expected, Tol tol = {},
                                       double scale = 0.0) {
  return near_parts(got.primal, expected.primal, got.dual, expected.dual, tol, scale);
}
inline Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
/// Dual quaternions compared component-wise (no sign folding: callers pass canonical forms).
inline ::testing::AssertionResult near(const DualQuaternion& got, const DualQuaternion& expected, Tol tol = {},
                                       double scale = 0.0) {
  auto p = near(wxyz(got.real), wxyz(expected.real), tol, scale);
  if (!p) return ::testing::AssertionFailure() << "real: " << p.message();
  auto d = near(wxyz(got.dual), wxyz(expected.dual), tol, scale);
  if (!d) return ::testing::AssertionFailure() << "dual: " << d.message();
  return ::testing::AssertionSuccess();
}
/// Two poses are the same rigid motion: equal rotation matrices and positions (sign-free). The
/// position is compared relative to max(|rho|, 1).
inline ::testing::AssertionResult same_pose(const Pose& got, const Pose& expected, Tol tol = kRoundTripTol) {
  auto r = near(got.rotation_matrix(), expected.rotation_matrix(), tol, 1.0);
  if (!r) return ::testing::AssertionFailure() << "rotation: " << r.message();
  auto t = near(got.position(), expected.position(), tol, 1.0);
  if (!t) return ::testing::AssertionFailure() << "position: " << t.message();
  return ::testing::AssertionSuccess();
}

// ---- random input ----------------------------------------------------------------------------

using Rng = std::mt19937_64;

inline double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
inline Eigen::Vector3d random_vector(Rng& rng, double scale = 1.0) {
  return {uniform(rng, -scale, scale), uniform(rng, -scale, scale), uniform(rng, -scale, scale)};
}
inline Eigen::Vector3d random_unit_vector(Rng& rng) {
  std::normal_distribution<double> n01;
  Eigen::Vector3d v;
  do v = Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}
inline DualVector random_dual_vector(Rng& rng, double primal_scale = 1.0, double dual_scale = 1.0) {
  return {random_vector(rng, primal_scale), random_vector(rng, dual_scale)};
}
inline Eigen::Quaterniond quaternion_angle_axis(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

/// A random pose: rotation angle uniform in [min_angle, max_angle] about a uniform axis, position
/// uniform in the cube [-max_translation, max_translation]^3.
struct PoseSampler {
  double min_angle = 0.0;
  double max_angle = kPi;
  double max_translation = 10.0;
  Pose operator()(Rng& rng) const {
    const double angle = uniform(rng, min_angle, max_angle);
    return Pose::from_rotation_position(quaternion_angle_axis(angle, random_unit_vector(rng)),
                                        random_vector(rng, max_translation));
  }
};
inline Pose random_pose(Rng& rng, double max_translation = 10.0) { return PoseSampler{0.0, kPi, max_translation}(rng); }

// ---- JSON lines ------------------------------------------------------------------------------

struct JsonLine {
  int number = 0;  ///< 1-based line number in its file
  nlohmann::json value;
};

inline std::string vectors_path(const std::string& file) { return std::string(DUALPOSE_VECTORS_DIR) + "/" + file; }
/// A file of tests/data/baseline: what the code gave before a change that keeps those bits.
inline std::string baseline_path(const std::string& file) { return std::string(DUALPOSE_BASELINE_DIR) + "/" + file; }

/// Every line of a JSON-lines file (blank lines are an error: nothing is skipped silently).
inline std::vector<JsonLine> read_jsonl(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<JsonLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    if (text.empty()) throw std::runtime_error(path + ":" + std::to_string(number) + ": empty line");
    lines.push_back({number, nlohmann::json::parse(text)});
  }
  return lines;
}

inline Eigen::Vector3d json_vec3(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
/// A quaternion [w, x, y, z].
inline Eigen::Quaterniond json_quat(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<double>()};
}
/// A row-major 3x3 matrix of 9 numbers.
inline Eigen::Matrix3d json_mat3(const nlohmann::json& j) {
  if (j.size() != 9) throw std::runtime_error("expected 9 numbers");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(3 * r + c).get<double>();
  return m;
}
/// A row-major 4x4 matrix of 16 numbers.
inline Eigen::Matrix4d json_mat4(const nlohmann::json& j) {
  if (j.size() != 16) throw std::runtime_error("expected 16 numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j.at(4 * r + c).get<double>();
  return m;
}
inline DualVector json_dual_vector(const nlohmann::json& j) {
  return {json_vec3(j.at("primal")), json_vec3(j.at("dual"))};
}
inline DualTensor json_dual_tensor(const nlohmann::json& j) {
  return {json_mat3(j.at("primal")), json_mat3(j.at("dual"))};
}
inline DualQuaternion json_dual_quaternion(const nlohmann::json& j) {
  return {json_quat(j.at("real")), json_quat(j.at("dual"))};
}

/// @return true when a and b hold the same bits, component by component (so 0 and -0 differ)
inline bool same_bits(const DualQuaternion& a, const DualQuaternion& b) {
  const Eigen::Vector4d pa[] = {a.real.coeffs(), a.dual.coeffs()}, pb[] = {b.real.coeffs(), b.dual.coeffs()};
  return std::memcmp(pa, pb, sizeof pa) == 0;
}

// ---- small independent references ------------------------------------------------------------

/// The dual tensor (I + eps skew(rho)) R built by hand (Condurache eq. 1).
inline DualTensor dual_tensor_by_hand(const Eigen::Matrix3d& r, const Eigen::Vector3d& rho) {
  return DualTensor{r, skew(rho) * r};
}

/// Central finite difference of order 4 (Richardson): (8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / (12 h).
/// Returns a plain value (never an Eigen expression that would refer to dead temporaries).
template <typename F>
auto derivative4(F&& f, double h) {
  using T = std::decay_t<decltype(f(h))>;
  const T plus = f(h), minus = f(-h), plus2 = f(2.0 * h), minus2 = f(-2.0 * h);
  const T result = (1.0 / (12.0 * h)) * (8.0 * (plus - minus) - (plus2 - minus2));
  return result;
}

// ---- a long-double reference for the Rodrigues branches ---------------------------------------

/// Dual numbers in long double, for reference values.
struct LDual {
  long double re = 0, du = 0;
};
inline LDual operator*(LDual a, LDual b) { return {a.re * b.re, a.re * b.du + a.du * b.re}; }
inline LDual operator/(LDual a, LDual b) { return {a.re / b.re, (a.du * b.re - a.re * b.du) / (b.re * b.re)}; }

/// v_k = tan((x_hat + k pi)/n) / sin(x_hat) * r_hat (Condurache eq. 4 with x_hat = a_hat/2), from a
/// canonical unit dual quaternion (cos x_hat, r_hat), in long double, written independently of the
/// core: sin x = |r| and cos x = w are taken from the data, never recomputed from x; the two branches
/// whose tangent sits next to its pole (2k = n near zero rotation, 2k + 1 = n near a half turn) use
/// the exact complementary forms -cot(x/n) and cot(c/n), c = pi/2 - x = atan2(w, |r|) (n >= 3; for
/// n = 1 the Gibbs vector's tan x = |r|/w is taken from the data).
/// Empty where the branch is singular (tangent pole) or undefined (k >= 1 at zero rotation).
inline std::optional<DualVector> reference_branch(const DualQuaternion& canonical, int n, int k) {
  using L = long double;
  const L pi = 3.141592653589793238462643383279502884L;
  const L w = canonical.real.w();
  const L rx = canonical.real.x(), ry = canonical.real.y(), rz = canonical.real.z();
  const L sin_x = std::sqrt(rx * rx + ry * ry + rz * rz);
  const L x = std::atan2(sin_x, w);
  if (sin_x == 0) {
    if (k != 0) return std::nullopt;
    // Pure translation (or identity): v_0 = r_hat / n exactly (tan(x/n)/sin(x) -> 1/n).
    return DualVector{Eigen::Vector3d::Zero(), canonical.dual.vec() / n};
  }
  const L x_du = -static_cast<L>(canonical.dual.w()) / sin_x;  // cos(x_hat) = w + eps w_d
  L t;
  if (n == 1) {
    if (w == 0) return std::nullopt;
    t = sin_x / w;  // tan x, straight from the data (exact at both ends)
  } else if (2 * k == n) {
    t = -1.0L / std::tan(x / n);
  } else if (2 * k + 1 == n) {
    const L c = std::atan2(w, sin_x);
    if (c == 0) return std::nullopt;
    t = 1.0L / std::tan(c / n);
  } else {
    t = std::tan((x + k * pi) / n);
  }
  const LDual tan_y{t, (1 + t * t) * x_du / n};
  const LDual sin_xh{sin_x, w * x_du};
  const LDual f = tan_y / sin_xh;
  DualVector out;
  for (int i = 0; i < 3; ++i) {
    const L r = canonical.real.vec()(i), rd = canonical.dual.vec()(i);
    out.primal(i) = static_cast<double>(f.re * r);
    out.dual(i) = static_cast<double>(f.re * rd + f.du * r);
  }
  return out;
}

}  // namespace dualpose::test
