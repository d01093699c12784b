#pragma once
// Who may integrate a sample, and whether poses may leave: decided once, as a sample enters the
// pipeline, for every transport alike (DDS, LCM, ROS 2). The pipeline itself only integrates and
// publishes; what an instance's role says about a sample sits behind this interface:
//   - the replay filter after a restart (state/replay_filter.hpp): a sample the restored state
//     holds already is skipped;
//   - the hot standby (state/standby_gate.hpp): it integrates every sample and publishes nothing
//     until it takes over;
//   - shards (shard/shard_admission.hpp): a body another instance owns is kept for a take-over;
//     a body this one comes to own starts from its last owner's state and the samples kept since.
// Every call is made under the pipeline's lock, on the receive threads: it must not block or
// throw, and allocates only where it keeps a sample or seeds a body.
#include <dualpose/body_timeline.hpp>

#include <cstdint>
#include <deque>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <vector>

namespace dualpose::service {

/// A twist sample as it reached the pipeline: from writer `source` (kUnknownSource where the
/// transport cannot tell) at `arrival_ns` (steady_ns()).
struct TwistArrival {
  TwistSample sample;
  SourceId source = kUnknownSource;
  std::int64_t arrival_ns = 0;
  /// The seq counts the body's samples (dualpose's own topics), so that a jump in it means samples
  /// missed; false where the transport derives it from the stamp (ROS 2).
  bool seq_counts = true;
};

/// Where a body new to this instance starts: a state another instance (or a checkpoint) left of
/// it, and the samples received since, oldest first, that the state does not hold yet.
struct BodySeed {
  std::optional<TimelineSnapshot> state;
  std::deque<TwistArrival> samples;
  void clear() noexcept {
    state.reset();
    samples.clear();
  }
};

class Admission {
 public:
  /// What the pipeline has of the sample's body.
  enum class Body : std::uint8_t {
    Known,   ///< the body is in the registry
    New,     ///< it is not, and there is room for it
    NoRoom,  ///< it is not, and the registry is full: an Integrate is refused (too_many_bodies), so seed nothing
  };
  enum class Verdict : std::uint8_t {
    Integrate,  ///< the pipeline integrates it (a body it does not have starts from the seed, if given)
    Skip,  ///< not for this instance to integrate (already integrated, or owned elsewhere); counted by the admission
    Kept,  ///< the admission kept the sample, for a take-over of the body later
  };

  virtual ~Admission() = default;
  /// A twist of `body`. For a New body an Integrate may fill `seed`.
  virtual Verdict admit_twist(std::string_view body, const TwistArrival& twist, Body known, BodySeed& seed) noexcept {
    (void)body, (void)twist, (void)known, (void)seed;
    return Verdict::Integrate;
  }
  /// A set pose of `body` (Integrate or Skip), as admit_twist().
  virtual Verdict admit_set_pose(std::string_view body, Body known, BodySeed& seed) noexcept {
    (void)body, (void)known, (void)seed;
    return Verdict::Integrate;
  }
  /// A take-over that no sample started (Pipeline::take_over): the seed of a body the pipeline
  /// does not have. false: not now (its state is on its way, or it is not this instance's).
  virtual bool seed(std::string_view body, std::int64_t now_ns, BodySeed& seed) noexcept {
    (void)body, (void)now_ns, (void)seed;
    return false;
  }
  /// Whether poses may leave this instance now (false on a standby). Read under the pipeline's
  /// lock before every publication, the catch-ups' included.
  virtual bool publishing() const noexcept { return true; }
};

/// Several admissions in order: the first verdict that is not Integrate wins; poses leave only when
/// every one says they may. At most one of them seeds bodies.
class AdmissionChain final : public Admission {
 public:
  AdmissionChain() = default;
  AdmissionChain(std::initializer_list<Admission*> links) : links_(links) {}
  void add(Admission& link) { links_.push_back(&link); }

  Verdict admit_twist(std::string_view body, const TwistArrival& twist, Body known, BodySeed& seed) noexcept override {
    for (Admission* a : links_)
      if (const Verdict v = a->admit_twist(body, twist, known, seed); v != Verdict::Integrate) return v;
    return Verdict::Integrate;
  }
  Verdict admit_set_pose(std::string_view body, Body known, BodySeed& seed) noexcept override {
    for (Admission* a : links_)
      if (const Verdict v = a->admit_set_pose(body, known, seed); v != Verdict::Integrate) return v;
    return Verdict::Integrate;
  }
  bool seed(std::string_view body, std::int64_t now_ns, BodySeed& seed) noexcept override {
    for (Admission* a : links_)
      if (a->seed(body, now_ns, seed)) return true;
    return false;
  }
  bool publishing() const noexcept override {
    for (const Admission* a : links_)
      if (!a->publishing()) return false;
    return true;
  }

 private:
  std::vector<Admission*> links_;
};

}  // namespace dualpose::service
