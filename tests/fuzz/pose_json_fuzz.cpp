// Fuzzes the JSON pose codecs (client/json/pose_json.hpp) with one pose object, as `dualpose
// convert` reads it: {"<form>": value} for any of the seven forms. Invariants: the input is
// refused with InputError (or is not JSON), or it gives a finite pose on SE(3) to 1e-12; and that
// pose, encoded in every form (Rodrigues of orders 1, 2 and 16) and decoded again, is accepted
// (a Rodrigues value the encoder itself marks singular excepted) and is the same rigid motion.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "json/pose_json.hpp"

using namespace dualpose;
using json::Json;

namespace {

constexpr double kOnSe3 = 1e-12;
/// Encoding rounds each number once (shortest round-trip text) and decoding re-projects, so a
/// round trip stays within a few ulps times the conditioning of the form; 1e-9 leaves room for
/// that without hiding a wrong formula.
constexpr double kRoundTrip = 1e-9;

/// The distance between two poses as rigid motions (q and -q are the same rotation): rotation as
/// the quaternion difference, position relative to max(1, |rho|).
double distance(const Pose& a, const Pose& b) {
  const Eigen::Vector4d qa = a.raw().real.coeffs(), qb = b.raw().real.coeffs();
  const double rotation = std::min((qa - qb).norm(), (qa + qb).norm());
  const Eigen::Vector3d pa = a.position(), pb = b.position();
  return std::max(rotation, (pa - pb).norm() / std::max(1.0, pa.norm()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Json value;
  try {
    value = Json::parse(data, data + size);
  } catch (const Json::exception&) {
    return 0;
  }
  Pose pose;
  try {
    pose = json::pose_from_json(value);
  } catch (const json::InputError&) {
    return 0;
  }
  FUZZ_CHECK(pose.allFinite(), "a non-finite pose was accepted: %s", fuzz::describe(pose).c_str());
  FUZZ_CHECK(fuzz::off_se3(pose) <= kOnSe3, "accepted pose %s is %.3g off SE(3)", fuzz::describe(pose).c_str(),
             fuzz::off_se3(pose));

  for (json::Form form : json::kAllForms) {
    for (int n : {1, 2, 16}) {
      if (form != json::Form::Rodrigues && n != 2) continue;  // the order only matters to Rodrigues
      const Json encoded = json::pose_to_json(pose, form, cayley_order(n));
      const std::string text = encoded.dump();
      if (form == json::Form::Rodrigues && encoded.at("singular").get<bool>()) continue;
      Pose again;
      try {
        again = json::pose_from_json(form, Json::parse(text), json::form_name(form));
      } catch (const std::exception& e) {
        FUZZ_CHECK(false, "pose %s encoded as %s is refused: %s", fuzz::describe(pose).c_str(), text.c_str(), e.what());
      }
      // A Rodrigues vector is as ill-conditioned as it is large (near its chart's singularity):
      // the bound scales by that, as in tests/cli/codec_pose_test.cpp.
      double bound = kRoundTrip;
      if (form == json::Form::Rodrigues) {
        const DualVector v = json::rodrigues_from_json(encoded).vector.value();
        bound *= std::max(1.0, v.primal.norm()) * std::max(1.0, v.dual.norm() / std::max(1.0, pose.position().norm()));
      }
      FUZZ_CHECK(distance(pose, again) <= bound, "pose %s through %s comes back %.3g away as %s",
                 fuzz::describe(pose).c_str(), text.c_str(), distance(pose, again), fuzz::describe(again).c_str());
    }
  }
  return 0;
}
