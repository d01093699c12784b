// integrate() and Integrator over integrate/offline_integration.hpp, the code of `dualpose
// integrate` (docs/python.md).
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bindings.hpp"
#include "forms.hpp"
#include "integrate/offline_integration.hpp"
#include "json/twist_json.hpp"
#include "json_objects.hpp"

namespace dualpose::python {

namespace {

/// A flag as a keyword argument: "--max-step" -> "max_step".
std::string keyword_of(std::string flag) {
  std::string out;
  for (std::size_t i = 0; i < flag.size(); ++i) {
    if (flag.compare(i, 2, "--") == 0) {
      ++i;
      continue;
    }
    out += flag[i] == '-' ? '_' : flag[i];
  }
  return out;
}

std::string keywords(bool with_to) {
  std::string out;
  for (std::string_view flag : integrate::kOptionFlags) {
    if (!with_to && flag == "--to") continue;
    out += (out.empty() ? "" : ", ") + keyword_of(std::string(flag));
  }
  return out;
}

std::vector<std::string> names_of(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>()};
  return value.cast<std::vector<std::string>>();
}

/// The CLI's options of the keyword arguments (`to` only where with_to).
integrate::Options options_of(const py::kwargs& config, bool with_to) {
  integrate::Options o;
  for (const auto& [key_object, value] : config) {
    const std::string key = key_object.cast<std::string>();
    if (key == "method")
      o.method = value.cast<std::string>();
    else if (key == "hold")
      o.hold = value.cast<std::string>();
    else if (key == "order")
      o.order = value.cast<int>();
    else if (key == "to" && with_to)
      o.to = names_of(value);
    else if (key == "initial")
      o.initial = py::isinstance<py::str>(value) ? value.cast<std::string>() : to_json(value).dump();
    else if (key == "max_step")
      o.max_step_s = value.cast<double>();
    else if (key == "gap_policy")
      o.gap_policy = value.cast<std::string>();
    else if (key == "max_gap_ns")
      o.max_gap_ns = value.cast<std::int64_t>();
    else if (key == "history_s")
      o.history.history_s = value.cast<double>();
    else if (key == "reorder_window_s")
      o.history.reorder_window_s = value.cast<double>();
    else
      throw py::type_error("unexpected keyword argument '" + key + "' (expected " + keywords(with_to) + ")");
    std::string flag = "--" + key;
    for (char& c : flag) c = c == '_' ? '-' : c;
    o.given.insert(flag);
  }
  return o;
}

std::unique_ptr<integrate::OfflineIntegration> make_integration(const integrate::Options& options) {
  try {
    return std::make_unique<integrate::OfflineIntegration>(options);
  } catch (const integrate::OptionError& e) {
    throw py::value_error(keyword_of(e.option()) + ": " + e.what());
  }
}

Frame frame_named(std::string_view name) {
  if (const std::optional<Frame> frame = parse_enum<Frame>(name)) return *frame;
  throw py::value_error("frame must be \"space\" or \"body\", got \"" + std::string(name) + "\"");
}

DualVector twist_of(const py::handle& twist) {
  const Batch b = batch_of(twist, {6}, "twist", "a twist (primal 3 rad/s, dual 3 m/s)");
  if (!b.shape.empty())
    throw py::value_error("twist: one twist has shape (6,), got " + shape_text([&] {
                            auto s = b.shape;
                            s.push_back(6);
                            return s;
                          }()));
  const double* x = b.row(0, 6);
  for (int k = 0; k < 6; ++k)
    if (!std::isfinite(x[k])) throw py::value_error("twist[" + std::to_string(k) + "]: not a finite number");
  return {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}};
}

/// InputError (a ValueError) for a name the wire cannot carry.
void checked_body(const std::string& body) { json::check_body_name(body); }

/// The stateful integration: the bodies of one OfflineIntegration.
class Integrator {
 public:
  explicit Integrator(const py::kwargs& config) : integration_(make_integration(options_of(config, false))) {}
  Integrator(const py::kwargs& config, bool with_to) : integration_(make_integration(options_of(config, with_to))) {}

  std::string push(const std::string& body, std::int64_t stamp_ns, std::uint64_t seq, const std::string& frame,
                   const py::handle& twist) {
    const TwistSample sample{stamp_ns, seq, frame_named(frame), twist_of(twist)};
    checked_body(body);
    return to_string(integration_->push(body, sample));
  }

  std::string set_pose(const std::string& body, std::int64_t stamp_ns, const py::handle& pose,
                       const std::string& form) {
    checked_body(body);
    if (body.empty()) throw py::value_error("body: must not be empty");
    const json::Form f = form_named(form);
    const Batch b = batch_of(pose, layout(f).shape, "pose", "a " + form + " pose");
    if (!b.shape.empty()) throw py::value_error("pose: one pose, not a batch " + shape_text(b.shape));
    const Pose p = read_pose(f, b.row(0, layout(f).width), integration_->order());
    return to_string(integration_->set_pose(body, stamp_ns, p));
  }

  Array pose(const std::string& body, const std::string& form, int branch) const {
    const BodyTimeline& timeline = started(body);
    const json::Form f = form_named(form);
    checked_branch(branch, integration_->order());
    Array out = output_array({}, layout(f).shape);
    write_pose(f, timeline.pose(), integration_->order(), branch, out.mutable_data());
    return out;
  }

  std::int64_t stamp_ns(const std::string& body) const { return started(body).stamp_ns(); }
  std::uint64_t seq(const std::string& body) const { return started(body).seq(); }
  std::vector<std::string> bodies() const { return integration_->body_names(); }

  /// One line of `dualpose integrate` (a dict): its output line, or None.
  py::object line(const py::handle& sample) {
    const json::Json input = to_json(sample);
    const std::optional<json::Json> out = integration_->line(input);
    return out ? from_json(*out) : py::none();
  }

  Array push_many(const py::handle& bodies, const py::handle& stamps, const py::handle& seqs, const py::handle& frames,
                  const py::handle& twists, const std::string& form) {
    const json::Form f = form_named(form);
    const Batch t = batch_of(twists, {6}, "twists", "twists (N, 6)");
    if (t.shape.size() != 1) throw py::value_error("twists: expected shape (N, 6), got " + shape_text(t.shape));
    const std::size_t n = t.rows;
    const auto stamp = integers<std::int64_t>(stamps, "stamps", n);
    const auto seq = integers<std::uint64_t>(seqs, "seqs", n);
    const std::vector<Frame> frame = frames_of(frames, n);
    // The names, held by a tuple for the loop without the GIL.
    const py::tuple names = py::isinstance<py::str>(bodies) ? py::make_tuple(bodies)
                                                            : py::tuple(py::reinterpret_borrow<py::object>(bodies));
    if (names.size() != 1 && names.size() != n)
      throw py::value_error("bodies: expected one name or " + std::to_string(n) + ", got " +
                            std::to_string(names.size()));
    std::vector<std::string_view> name(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
      Py_ssize_t size = 0;
      const char* utf8 = PyUnicode_Check(names[i].ptr()) ? PyUnicode_AsUTF8AndSize(names[i].ptr(), &size) : nullptr;
      if (utf8 == nullptr) {
        PyErr_Clear();
        throw py::type_error("bodies[" + std::to_string(i) + "]: expected a str");
      }
      name[i] = std::string_view(utf8, static_cast<std::size_t>(size));
      if (name.size() == 1 || i == 0 || name[i] != name[i - 1]) checked_body(std::string(name[i]));
    }
    const Layout& out_layout = layout(f);
    Array out = output_array({static_cast<py::ssize_t>(n)}, out_layout.shape);
    double* o = out.mutable_data();
    std::string body;
    const double* tw = t.row(0, 6);
    for_each_row({static_cast<py::ssize_t>(n)}, n, [&](std::size_t i) {
      const std::string_view here = name[name.size() == 1 ? 0 : i];
      if (here != body) body.assign(here);
      const double* x = tw + 6 * i;
      integration_->push(body, TwistSample{stamp[i], seq[i], frame[i], {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}});
      write_pose(f, integration_->find(body)->pose(), integration_->order(), 0, o + i * out_layout.width);
    });
    return out;
  }

 private:
  const BodyTimeline& started(const std::string& body) const {
    const BodyTimeline* timeline = integration_->find(body);
    if (timeline == nullptr || !timeline->started()) throw py::key_error(body);
    return *timeline;
  }

  template <class T>
  static std::vector<T> integers(const py::handle& values, const char* argument, std::size_t n) {
    const py::array a = py::array::ensure(values);
    if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
      throw py::type_error(std::string(argument) + ": expected an array of integers");
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n)
      throw py::value_error(std::string(argument) + ": expected shape (" + std::to_string(n) + ",)");
    if constexpr (std::is_unsigned_v<T>) {
      if (a.dtype().kind() == 'i') {
        const auto s = py::array_t<std::int64_t, py::array::forcecast>::ensure(a);
        for (py::ssize_t i = 0; i < s.shape(0); ++i)
          if (s.at(i) < 0) throw py::value_error(std::string(argument) + "[" + std::to_string(i) + "]: negative");
      }
    }
    const auto typed = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
    return std::vector<T>(typed.data(), typed.data() + n);
  }

  static std::vector<Frame> frames_of(const py::handle& frames, std::size_t n) {
    if (py::isinstance<py::str>(frames)) return std::vector<Frame>(n, frame_named(frames.cast<std::string>()));
    const py::array a = py::array::ensure(frames);
    if (a && (a.dtype().kind() == 'i' || a.dtype().kind() == 'u')) {
      std::vector<Frame> out;
      for (std::int64_t code : integers<std::int64_t>(frames, "frames", n)) {
        if (code != 0 && code != 1) throw py::value_error("frames: 0 (space) or 1 (body), got " + std::to_string(code));
        out.push_back(static_cast<Frame>(code));
      }
      return out;
    }
    PyErr_Clear();
    std::vector<Frame> out;
    for (const std::string& name : frames.cast<std::vector<std::string>>()) out.push_back(frame_named(name));
    if (out.size() != n)
      throw py::value_error("frames: expected " + std::to_string(n) + ", got " + std::to_string(out.size()));
    return out;
  }

  std::unique_ptr<integrate::OfflineIntegration> integration_;
};

py::list integrate_samples(const py::iterable& samples, const py::handle& to, const std::string& errors,
                           py::kwargs config) {
  if (errors != "line" && errors != "raise") throw py::value_error("errors must be \"line\" or \"raise\"");
  config["to"] = to;
  Integrator integrator(config, true);
  py::list out;
  std::size_t index = 0;
  for (const py::handle sample : samples) {
    try {
      const py::object line = integrator.line(sample);
      if (!line.is_none()) out.append(line);
    } catch (const std::exception& e) {
      if (dynamic_cast<const py::error_already_set*>(&e) || dynamic_cast<const py::builtin_exception*>(&e)) throw;
      if (errors == "raise") throw py::value_error("sample " + std::to_string(index) + ": " + e.what());
      py::dict line;
      line["error"] = e.what();
      out.append(line);
    }
    ++index;
  }
  return out;
}

}  // namespace

void bind_integrate(py::module_& m) {
  m.def("integrate", &integrate_samples, py::arg("samples"), py::kw_only(), py::arg("to") = "dual_quaternion",
        py::arg("errors") = "line", docs::kIntegrate);
  py::class_<Integrator>(m, "Integrator", docs::kIntegrator)
      .def(py::init<const py::kwargs&>())
      .def("push", &Integrator::push, py::arg("body"), py::arg("stamp_ns"), py::arg("seq"), py::arg("frame"),
           py::arg("twist"), docs::kPush)
      .def("push_many", &Integrator::push_many, py::arg("bodies"), py::arg("stamps"), py::arg("seqs"),
           py::arg("frames"), py::arg("twists"), py::kw_only(), py::arg("form") = "dual_quaternion", docs::kPushMany)
      .def("set_pose", &Integrator::set_pose, py::arg("body"), py::arg("stamp_ns"), py::arg("pose"), py::kw_only(),
           py::arg("form") = "dual_quaternion", docs::kSetPose)
      .def("pose", &Integrator::pose, py::arg("body"), py::arg("form") = "dual_quaternion", py::kw_only(),
           py::arg("branch") = 0, docs::kPose)
      .def("stamp_ns", &Integrator::stamp_ns, py::arg("body"), "The stamp (ns) of the body's latest pose.")
      .def("seq", &Integrator::seq, py::arg("body"), "The seq of the body's latest pose.")
      .def_property_readonly("bodies", &Integrator::bodies, "The names of the bodies seen.")
      .def("line", &Integrator::line, py::arg("line"),
           "One input line of `dualpose integrate` (a dict): its output line as a dict, or None. Raises ValueError "
           "for a line that fails.");
}

}  // namespace dualpose::python
