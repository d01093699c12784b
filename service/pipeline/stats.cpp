#include "pipeline/stats.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <limits>

namespace dualpose::service {

std::string latency_text(double us) { return std::isnan(us) ? "n/a" : fmt::format("{:.1f}us", us); }

double LatencyHistogram::quantile(const Snapshot& now, const Snapshot& before, double q) noexcept {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) total += now[i] - before[i];
  if (total == 0) return std::numeric_limits<double>::quiet_NaN();
  // The smallest bucket whose cumulative count reaches ceil(q * total) (nearest-rank).
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    seen += now[i] - before[i];
    if (seen >= rank && seen > 0) return value(i);
  }
  return value(kBuckets - 1);
}

}  // namespace dualpose::service
