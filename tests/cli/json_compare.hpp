#pragma once
// Test helpers: read JSON lines, compare JSON trees numerically.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "json/json_fwd.hpp"

namespace dualpose::test {

using json::Json;

inline std::vector<Json> read_json_lines(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<Json> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(Json::parse(line));
  return lines;
}

inline std::string vectors_file(const std::string& name) { return std::string(DUALPOSE_VECTORS_DIR) + "/" + name; }
/// A file of tests/data/baseline: what the code gave before a change that keeps those bits.
inline std::string baseline_file(const std::string& name) { return std::string(DUALPOSE_BASELINE_DIR) + "/" + name; }

inline double max_abs(const Json& array) {
  double m = 0.0;
  for (const Json& x : array)
    if (x.is_number()) m = std::max(m, std::abs(x.get<double>()));
  return m;
}

/// Empty when `actual` matches `expected`: same structure, equal strings, booleans and nulls,
/// numbers within abs + rel * scale, where the scale of a number in an array of numbers is the
/// largest magnitude in that array (a vector is compared as a vector), else its own magnitude.
inline std::string json_mismatch(const Json& actual, const Json& expected, double rel = 1e-9, double abs = 1e-12,
                                 const std::string& path = "$", double scale = -1.0) {
  if (expected.is_number()) {
    if (!actual.is_number()) return path + ": expected a number, got " + actual.dump();
    const double a = actual.get<double>(), e = expected.get<double>();
    const double s = scale >= 0.0 ? scale : std::max(std::abs(a), std::abs(e));
    if (!(std::abs(a - e) <= abs + rel * s))
      return path + ": " + actual.dump() + " != " + expected.dump() + " (diff " + std::to_string(std::abs(a - e)) + ")";
    return {};
  }
  if (expected.is_array()) {
    if (!actual.is_array() || actual.size() != expected.size())
      return path + ": expected an array of " + std::to_string(expected.size()) + ", got " + actual.dump();
    const double s = std::max(max_abs(actual), max_abs(expected));
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (auto m = json_mismatch(actual[i], expected[i], rel, abs, path + "[" + std::to_string(i) + "]", s); !m.empty())
        return m;
    return {};
  }
  if (expected.is_object()) {
    if (!actual.is_object() || actual.size() != expected.size())
      return path + ": expected " + expected.dump() + ", got " + actual.dump();
    for (const auto& item : expected.items()) {
      if (!actual.contains(item.key())) return path + ": missing key " + item.key();
      if (auto m = json_mismatch(actual[item.key()], item.value(), rel, abs, path + "." + item.key()); !m.empty())
        return m;
    }
    return {};
  }
  if (actual != expected) return path + ": " + actual.dump() + " != " + expected.dump();
  return {};
}

}  // namespace dualpose::test
