// The live client over client/dds: PoseSubscriber, TwistPublisher, set_pose (docs/python.md).
// Every wait runs without the GIL in slices, checking for signals between them, so that Ctrl-C
// raises KeyboardInterrupt within a slice.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <tuple>
#include <variant>

#include "bindings.hpp"
#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "dds/qos.hpp"
#include "dds/set_pose_writer.hpp"
#include "dds/twist_publisher.hpp"
#include "forms.hpp"
#include "json/twist_json.hpp"
#include "wire/limits.hpp"

namespace dualpose::python {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kSlice = std::chrono::milliseconds(50);

std::chrono::nanoseconds duration_of(double seconds, const char* argument) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw py::value_error(std::string(argument) + " must be a finite number of seconds >= 0");
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(seconds));
}

/// Raises what a signal handler set (KeyboardInterrupt for Ctrl-C); called with the GIL.
void check_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

dds::Participant participant_of(const std::optional<std::uint32_t>& domain) {
  if (domain && *domain > wire::kMaxDomainId)
    throw py::value_error("domain must be in 0.." + std::to_string(wire::kMaxDomainId));
  py::gil_scoped_release release;
  return dds::Participant(domain ? static_cast<dds_domainid_t>(*domain) : DDS_DOMAIN_DEFAULT);
}

/// Calls `step(slice)` without the GIL until it returns true or `timeout` passes (then false).
template <class Step>
bool wait_in_slices(std::chrono::nanoseconds timeout, Step&& step) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto left = deadline - Clock::now();
    const auto slice = std::max(std::chrono::nanoseconds::zero(), std::min<std::chrono::nanoseconds>(left, kSlice));
    bool done;
    {
      py::gil_scoped_release release;
      done = step(slice);
    }
    if (done) return true;
    check_signals();
    if (Clock::now() >= deadline) return false;
  }
}

/// A DDS entity of the client library with its own participant; close() deletes both (the
/// participant last), without the GIL, as Cyclone's threads may need a moment to stop.
template <class Entity>
class OnParticipant {
 public:
  /// `make(participant)` creates the entity (without the GIL).
  template <class Make>
  OnParticipant(const std::optional<std::uint32_t>& domain, Make&& make) : participant_(participant_of(domain)) {
    py::gil_scoped_release release;
    entity_ = make(*participant_);
  }
  Entity& get() {
    if (!entity_) throw py::value_error("closed");
    return *entity_;
  }
  void close() {
    py::gil_scoped_release release;
    entity_.reset();
    participant_.reset();
  }

 private:
  std::optional<dds::Participant> participant_;  // outlives the entity (declared first)
  std::unique_ptr<Entity> entity_;
};

Frame frame_named(const std::string& name) {
  if (const std::optional<Frame> frame = parse_enum<Frame>(name)) return *frame;
  throw py::value_error("frame must be \"space\" or \"body\", got \"" + name + "\"");
}

class PoseSubscriber {
 public:
  using Item = std::tuple<std::string, std::int64_t, std::uint64_t, Array>;

  PoseSubscriber(const std::string& form, int order, int branch, std::optional<std::uint32_t> domain,
                 const std::string& prefix, std::int32_t depth)
      : form_(form_named(form)),
        order_(&checked_order(order)),
        branch_(checked_branch(branch, *order_)),
        subscriber_(domain, [options = subscriber_options(prefix, depth)](const dds::Participant& p) {
          return std::make_unique<dds::PoseSubscriber>(p, wire::PoseKind::DualQuaternion, options);
        }) {}

  py::list take(double timeout_s) {
    std::vector<dds::PoseMessage> got;
    wait_in_slices(duration_of(timeout_s, "timeout"), [&](std::chrono::nanoseconds slice) {
      if (std::optional<dds::PoseMessage> m = subscriber().wait(slice)) {
        got.push_back(*m);
        const std::vector<dds::PoseMessage> more = subscriber().take();
        got.insert(got.end(), more.begin(), more.end());
        return true;
      }
      return false;
    });
    py::list out;
    for (const dds::PoseMessage& m : got) out.append(item_of(m));
    return out;
  }

  /// The next pose, waiting as long as it takes (Ctrl-C stops it).
  py::object next() {
    while (pending_.empty()) {
      for (const py::handle item : take(1.0)) pending_.push_back(py::reinterpret_borrow<py::object>(item));
    }
    py::object item = pending_.front();
    pending_.pop_front();
    return item;
  }

  std::int32_t matched_writers() { return subscriber().matched_writers(); }
  bool wait_for_writers(std::int32_t n, double timeout_s) {
    return wait_in_slices(duration_of(timeout_s, "timeout"),
                          [&](std::chrono::nanoseconds slice) { return subscriber().wait_for_writers(n, slice); });
  }
  void close() { subscriber_.close(); }

 private:
  dds::PoseSubscriber& subscriber() { return subscriber_.get(); }
  static dds::PoseSubscriberOptions subscriber_options(const std::string& prefix, std::int32_t depth) {
    if (depth < 1) throw py::value_error("depth must be at least 1");
    dds::PoseSubscriberOptions options;
    options.names.prefix = prefix;
    options.depth = depth;
    return options;
  }

  py::object item_of(const dds::PoseMessage& m) const {
    const auto& msg = std::get<dualpose_msg_DualQuaternionPose>(m);
    Array value = output_array({}, layout(form_).shape);
    write_pose(form_, dds::to_pose(msg), *order_, branch_, value.mutable_data());
    return py::make_tuple(std::string(dds::body_of(m)), msg.stamp_ns, msg.seq, value);
  }

  json::Form form_;
  const CayleyOrder* order_;
  int branch_;
  OnParticipant<dds::PoseSubscriber> subscriber_;
  std::deque<py::object> pending_;
};

class TwistPublisher {
 public:
  TwistPublisher(std::optional<std::uint32_t> domain, const std::string& prefix, std::int32_t depth,
                 const std::string& durability)
      : publisher_(domain, [options = publisher_options(prefix, depth, durability)](const dds::Participant& p) {
          return std::make_unique<dds::TwistPublisher>(p, options);
        }) {}

  void send(const std::string& body, std::int64_t stamp_ns, std::uint64_t seq, const std::string& frame,
            const py::handle& twist) {
    json::check_body_name(body);
    const Batch b = batch_of(twist, {6}, "twist", "a twist (primal 3, dual 3)");
    if (!b.shape.empty()) throw py::value_error("twist: one twist has shape (6,)");
    const double* x = b.row(0, 6);
    for (int k = 0; k < 6; ++k)
      if (!std::isfinite(x[k])) throw py::value_error("twist[" + std::to_string(k) + "]: not a finite number");
    const TwistSample sample{stamp_ns, seq, frame_named(frame), {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}};
    py::gil_scoped_release release;
    publisher().publish(body, sample);
  }

  std::int32_t matched_readers() { return publisher().matched_readers(); }
  bool wait_for_readers(std::int32_t n, double timeout_s) {
    return wait_in_slices(duration_of(timeout_s, "timeout"),
                          [&](std::chrono::nanoseconds slice) { return publisher().wait_for_readers(n, slice); });
  }
  bool wait_for_acks(double timeout_s) {
    return wait_in_slices(duration_of(timeout_s, "timeout"),
                          [&](std::chrono::nanoseconds slice) { return publisher().wait_for_acks(slice); });
  }
  void close() { publisher_.close(); }

 private:
  static dds::TwistPublisherOptions publisher_options(const std::string& prefix, std::int32_t depth,
                                                      const std::string& durability) {
    dds::TwistPublisherOptions options;
    options.names.prefix = prefix;
    if (depth < 1) throw py::value_error("depth must be at least 1");
    options.depth = depth;
    const std::optional<dds::Durability> d = parse_enum<dds::Durability>(durability);
    if (!d) throw py::value_error("durability must be \"volatile\" or \"transient-local\"");
    options.durability = *d;
    return options;
  }
  dds::TwistPublisher& publisher() { return publisher_.get(); }
  OnParticipant<dds::TwistPublisher> publisher_;
};

void set_pose_live(const std::string& body, const py::handle& pose, const std::string& form,
                   std::optional<std::int64_t> stamp_ns, std::optional<std::uint32_t> domain, const std::string& prefix,
                   double timeout_s) {
  if (body.empty()) throw py::value_error("body: must not be empty");
  json::check_body_name(body);
  const json::Form f = form_named(form);
  const Array checked = convert_array(pose, f, json::Form::DualQuaternion, cayley_order(2), 0, "pose");
  if (checked.ndim() != 1) throw py::value_error("pose: one pose, not a batch");
  const double* q = checked.data();
  const Pose p = Pose::from_dual_quaternion({{q[0], q[1], q[2], q[3]}, {q[4], q[5], q[6], q[7]}});
  const std::int64_t stamp =
      stamp_ns
          ? *stamp_ns
          : std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
  const auto timeout = duration_of(timeout_s, "timeout");
  const std::optional<dds::Participant> participant = participant_of(domain);
  py::gil_scoped_release release;
  dds::write_set_pose(*participant, dds::TopicNames{prefix}, body, stamp, p, timeout);
}

}  // namespace

void bind_live(py::module_& m) {
  py::class_<PoseSubscriber>(m, "PoseSubscriber", docs::kPoseSubscriber)
      .def(py::init<const std::string&, int, int, std::optional<std::uint32_t>, const std::string&, std::int32_t>(),
           py::arg("form") = "dual_quaternion", py::kw_only(), py::arg("order") = 2, py::arg("branch") = 0,
           py::arg("domain") = py::none(), py::arg("prefix") = std::string(wire::kDefaultTopicPrefix),
           py::arg("depth") = 1000)
      .def("take", &PoseSubscriber::take, py::arg("timeout") = 1.0,
           "Every pose received: a list of (body, stamp_ns, seq, ndarray), waiting up to `timeout` s for the first.")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &PoseSubscriber::next)
      .def_property_readonly("matched_writers", &PoseSubscriber::matched_writers,
                             "How many pose writers (dualposed instances) are matched.")
      .def("wait_for_writers", &PoseSubscriber::wait_for_writers, py::arg("n") = 1, py::arg("timeout") = 10.0,
           "True once at least n writers are matched, False after `timeout` s.")
      .def("close", &PoseSubscriber::close, "Deletes the reader and its participant.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PoseSubscriber& self, const py::args&) { self.close(); });
  py::class_<TwistPublisher>(m, "TwistPublisher", docs::kTwistPublisher)
      .def(py::init<std::optional<std::uint32_t>, const std::string&, std::int32_t, const std::string&>(),
           py::kw_only(), py::arg("domain") = py::none(), py::arg("prefix") = std::string(wire::kDefaultTopicPrefix),
           py::arg("depth") = 1000, py::arg("durability") = "transient-local")
      .def("send", &TwistPublisher::send, py::arg("body"), py::arg("stamp_ns"), py::arg("seq"), py::arg("frame"),
           py::arg("twist"), "Publishes one twist sample (frame \"space\" or \"body\", twist (6,) primal then dual).")
      .def_property_readonly("matched_readers", &TwistPublisher::matched_readers, "How many twist readers are matched.")
      .def("wait_for_readers", &TwistPublisher::wait_for_readers, py::arg("n") = 1, py::arg("timeout") = 10.0,
           "True once at least n readers (e.g. a dualposed) are matched, False after `timeout` s.")
      .def("wait_for_acks", &TwistPublisher::wait_for_acks, py::arg("timeout") = 10.0,
           "True once every matched reader acknowledged every sample, False after `timeout` s.")
      .def("close", &TwistPublisher::close, "Deletes the writer and its participant.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](TwistPublisher& self, const py::args&) { self.close(); });
  m.def("set_pose", &set_pose_live, py::arg("body"), py::arg("pose"), py::kw_only(),
        py::arg("form") = "dual_quaternion", py::arg("stamp_ns") = py::none(), py::arg("domain") = py::none(),
        py::arg("prefix") = std::string(wire::kDefaultTopicPrefix), py::arg("timeout") = 10.0, docs::kSetPoseLive);
}

}  // namespace dualpose::python
