#include "stats.hpp"

#include <cmath>
#include <limits>

namespace dualpose::service {

const char* slot_name(std::size_t s) noexcept {
  switch (static_cast<Reject>(s)) {
    case Reject::BadFrame: return "bad_frame";
    case Reject::EmptyBody: return "empty_body";
    case Reject::TooManyBodies: return "too_many_bodies";
    case Reject::Internal: return "internal_error";
    case Reject::Malformed: return "malformed";
    case Reject::Count: break;
  }
  if (s < kIntegratorSlots) return to_string(static_cast<SampleStatus>(s));
  return "unknown";
}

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
