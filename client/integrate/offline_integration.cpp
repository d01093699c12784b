#include "integrate/offline_integration.hpp"

#include <exception>

#include "json/twist_json.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::integrate {

namespace {

/// The flag that sets an IntegratorConfig member, for messages ("" for a member no flag sets).
std::string flag_of(const char* field) {
  const std::string_view f = field;
  if (f == "order") return "--order";
  if (f == "max_step_s") return "--max-step";
  if (f == "max_gap_ns") return "--max-gap-ns";
  if (f == "initial") return "--initial";
  return "";
}

/// The enumerator named `name`, else OptionError naming `flag` and the names allowed.
template <class E>
E named(const std::string& name, const char* flag) {
  if (const std::optional<E> value = parse_enum<E>(name)) return *value;
  throw OptionError(flag, "\"" + name + "\" is not one of " + wire::joined_enum_names<E>());
}

/// The integrator configuration of the options.
IntegratorConfig make_config(const Options& options) {
  IntegratorConfig config;
  config.method = named<Method>(options.method, "--method");
  config.hold = named<Hold>(options.hold, "--hold");
  config.order = options.order;
  config.max_step_s = options.max_step_s;
  config.gap_policy = named<GapPolicy>(options.gap_policy, "--gap-policy");
  config.max_gap_ns = options.max_gap_ns;
  if (!options.initial.empty()) {
    try {
      config.initial = json::pose_from_json(json::Json::parse(options.initial));
    } catch (const std::exception& e) {
      throw OptionError("--initial", e.what());
    }
  }
  if (const auto fault = config.fault()) {
    // Blame the first flag given that the fault involves (a default alone is never at fault).
    std::string blamed = fault->field;
    for (const char* field : {fault->field, fault->also[0], fault->also[1]})
      if (field != nullptr && options.given.count(flag_of(field))) {
        blamed = flag_of(field);
        break;
      }
    throw OptionError(blamed, fault->message);
  }
  return config;
}

HistoryConfig checked_history(const HistoryConfig& history) {
  try {
    history.validate();
  } catch (const std::invalid_argument& e) {
    throw OptionError("--history-s/--reorder-window-s", e.what());
  }
  return history;
}

std::vector<json::Form> forms_of(const std::vector<std::string>& names) {
  std::vector<json::Form> forms;
  for (const std::string& name : names) forms.push_back(named<json::Form>(name, "--to"));
  return forms;
}

/// A set-pose line: {"body":..,"stamp_ns":..,"set_pose":POSE_OBJECT}.
struct SetPoseLine {
  std::string body;
  std::int64_t stamp_ns = 0;
  Pose pose;
};
std::optional<SetPoseLine> set_pose_from_json(const json::Json& input) {
  if (!input.is_object() || !input.contains("set_pose")) return std::nullopt;
  for (const auto& [key, value] : input.items())
    if (key != "body" && key != "stamp_ns" && key != "set_pose")
      throw json::InputError("set_pose line: unknown member \"" + key + "\"");
  SetPoseLine line;
  if (!input.contains("body") || !input.at("body").is_string() || input.at("body").get<std::string>().empty())
    throw json::InputError("set_pose line: \"body\" must be a non-empty string");
  line.body = input.at("body").get<std::string>();
  if (!input.contains("stamp_ns") || !input.at("stamp_ns").is_number_integer())
    throw json::InputError("set_pose line: \"stamp_ns\" must be an integer");
  line.stamp_ns = input.at("stamp_ns").get<std::int64_t>();
  line.pose = json::pose_from_json(input.at("set_pose"));
  return line;
}

}  // namespace

OfflineIntegration::OfflineIntegration(const Options& options)
    : config_(make_config(options)),
      history_(checked_history(options.history)),
      order_(&cayley_order(config_.order)),
      forms_(forms_of(options.to)),
      pool_() {}

BodyTimeline& OfflineIntegration::body(const std::string& name) {
  return bodies_.try_emplace(name, config_, history_, pool_).first->second;
}

const BodyTimeline* OfflineIntegration::find(const std::string& body) const {
  const auto it = bodies_.find(body);
  return it == bodies_.end() ? nullptr : &it->second;
}

std::vector<std::string> OfflineIntegration::body_names() const {
  std::vector<std::string> names;
  names.reserve(bodies_.size());
  for (const auto& entry : bodies_) names.push_back(entry.first);
  return names;
}

SampleStatus OfflineIntegration::push(const std::string& body_name, const TwistSample& sample) {
  const SampleStatus status = body(body_name).push(sample).status;
  if (!accepted(status)) throw json::InputError(body_name + ": " + to_string(status));
  return status;
}

SetPoseStatus OfflineIntegration::set_pose(const std::string& body_name, std::int64_t stamp_ns, const Pose& pose) {
  const SetPoseStatus status = body(body_name).set_pose(stamp_ns, pose);
  if (!applied(status)) throw json::InputError(body_name + ": " + to_string(status));
  return status;
}

json::Json OfflineIntegration::output(const std::string& body_name, const BodyTimeline& timeline) const {
  json::Json out{{"body", body_name}, {"stamp_ns", timeline.stamp_ns()}, {"seq", timeline.seq()}};
  for (json::Form form : forms_)
    out[std::string(json::form_name(form))] = json::pose_to_json(timeline.pose(), form, *order_);
  return out;
}

std::optional<json::Json> OfflineIntegration::line(const json::Json& input) {
  if (!input.is_object()) throw json::InputError(std::string("expected a JSON object, got ") + input.type_name());
  if (const std::optional<SetPoseLine> set = set_pose_from_json(input)) {
    if (set_pose(set->body, set->stamp_ns, set->pose) == SetPoseStatus::Started)
      return std::nullopt;  // nothing before the first twist
    return output(set->body, *find(set->body));
  }
  const json::BodyTwistSample in = json::twist_sample_from_json(input);
  push(in.body, in.sample);
  return output(in.body, *find(in.body));
}

}  // namespace dualpose::integrate
