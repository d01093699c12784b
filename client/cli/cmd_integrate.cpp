// dualpose integrate [--method M] [--hold H] [--order n] [--to NAME,...] [--initial POSE_JSON]
//                    [--max-step S] [--gap-policy reset|hold] [--max-gap-ns N]
//                    [--history-s S] [--reorder-window-s S] [--input FILE.mcap]  (docs/protocol.md §CLI)
//
// Twist samples in (docs/protocol.md §Twist samples), one pose out after each accepted sample:
// {"body":..,"stamp_ns":..,"seq":..,NAME:..}. Each body has its own BodyTimeline, the very code
// the service runs on a live stream (sessions, retained history, reorder window; every sample
// from one unknown writer, as on LCM); bodies are independent and may be interleaved. A sample
// the body rejects fails its line ({"error":"<body>: <reason>"}) and changes nothing (but may
// count towards a take-over, README "State and recovery"). A line
// {"body":..,"stamp_ns":..,"set_pose":POSE_OBJECT} sets the body's pose at that stamp as
// `dualpose set-pose` does; it prints the corrected latest pose when the body had started.
// --input FILE.mcap reads a recording's twists and set poses instead of stdin (docs/mcap.md): each
// message becomes the line above that it stands for, in log-time order, and runs the same code.
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "cli/commands.hpp"
#include "cli/jsonl.hpp"
#include "dualpose/body_timeline.hpp"
#include "dualpose/integrator.hpp"
#include "json/pose_json.hpp"
#include "json/twist_json.hpp"
#include "mcap/reader.hpp"
#include "recording/inputs.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::cli {

namespace {

struct IntegrateOptions {
  std::string method = to_string(Method::CayleyRk4);
  std::string hold = to_string(Hold::Linear);
  int order = 2;
  std::vector<std::string> to{std::string(json::form_name(json::Form::DualQuaternion))};
  std::string initial;  // a pose object, e.g. {"matrix":[...]}; empty: identity
  double max_step_s = IntegratorConfig{}.max_step_s;
  std::string gap_policy = to_string(IntegratorConfig{}.gap_policy);
  std::int64_t max_gap_ns = IntegratorConfig{}.max_gap_ns;
  HistoryConfig history;
  std::string input;            // an MCAP recording instead of stdin
  std::set<std::string> given;  // the flags on the command line ("--order", ...)
};

/// The flag that sets an IntegratorConfig member, for messages ("" for a member no flag sets).
std::string flag_of(const char* field) {
  const std::string_view f = field;
  if (f == "order") return "--order";
  if (f == "max_step_s") return "--max-step";
  if (f == "max_gap_ns") return "--max-gap-ns";
  if (f == "initial") return "--initial";
  return "";
}

/// The integrator configuration of the options (names already checked by CLI11).
IntegratorConfig make_config(const IntegrateOptions& options) {
  IntegratorConfig config;
  config.method = *parse_enum<Method>(options.method);
  config.hold = *parse_enum<Hold>(options.hold);
  config.order = options.order;
  config.max_step_s = options.max_step_s;
  config.gap_policy = *parse_enum<GapPolicy>(options.gap_policy);
  config.max_gap_ns = options.max_gap_ns;
  if (!options.initial.empty()) {
    try {
      config.initial = json::pose_from_json(json::Json::parse(options.initial));
    } catch (const std::exception& e) {
      throw CLI::ValidationError("--initial", e.what());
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
    throw CLI::ValidationError(blamed, fault->message);
  }
  return config;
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

void run_integrate(const IntegrateOptions& options) {
  const IntegratorConfig config = make_config(options);  // outlives every body below
  try {
    options.history.validate();
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--history-s/--reorder-window-s", e.what());
  }
  const CayleyOrder& order = cayley_order(config.order);
  std::vector<json::Form> forms;
  for (const std::string& name : options.to) forms.push_back(*json::form_from_name(name));
  HistoryPool pool;  // declared before the bodies: they give their blocks back to it
  std::unordered_map<std::string, BodyTimeline> bodies;
  auto body_of = [&](const std::string& name) -> BodyTimeline& {
    return bodies.try_emplace(name, config, options.history, pool).first->second;
  };

  const LineHandler handler = [&](const json::Json& input) -> std::optional<json::Json> {
    if (const std::optional<SetPoseLine> set = set_pose_from_json(input)) {
      BodyTimeline& body = body_of(set->body);
      const SetPoseStatus status = body.set_pose(set->stamp_ns, set->pose);
      if (!applied(status)) throw json::InputError(set->body + ": " + to_string(status));
      if (status == SetPoseStatus::Started) return std::nullopt;  // nothing before the first twist
      json::Json out{{"body", set->body}, {"stamp_ns", body.stamp_ns()}, {"seq", body.seq()}};
      for (json::Form form : forms)
        out[std::string(json::form_name(form))] = json::pose_to_json(body.pose(), form, order);
      return out;
    }
    const json::BodyTwistSample in = json::twist_sample_from_json(input);
    BodyTimeline& body = body_of(in.body);
    const SampleStatus status = body.push(in.sample).status;
    if (!accepted(status)) throw json::InputError(in.body + ": " + to_string(status));
    json::Json out{{"body", in.body}, {"stamp_ns", body.stamp_ns()}, {"seq", body.seq()}};
    for (json::Form form : forms)
      out[std::string(json::form_name(form))] = json::pose_to_json(body.pose(), form, order);
    return out;
  };
  if (options.input.empty()) return run_json_lines_or_fail("integrate", handler);
  mcap::Reader reader(options.input);
  bool failed = false;
  recording::for_each_input(reader, [&](const json::Json& line, const std::string& where) {
    const bool ok = run_json_input(line, std::cout, std::cerr, "integrate", where, handler);
    failed = failed || !ok;
    return ok;
  });
  if (failed) throw CLI::RuntimeError(1);
}

}  // namespace

void register_integrate(CLI::App& app) {
  auto options = std::make_shared<IntegrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "integrate",
      "Integrate twist samples (one JSON object a line, docs/protocol.md §Twist samples) into poses, per body");
  sub->add_option("--method", options->method, "Integration method: " + wire::enum_help_text<Method>())
      ->check(CLI::IsMember(wire::enum_name_list<Method>()))
      ->capture_default_str();
  sub->add_option("--hold", options->hold, "The twist between samples: " + wire::enum_help_text<Hold>())
      ->check(CLI::IsMember(wire::enum_name_list<Hold>()))
      ->capture_default_str();
  sub->add_option("--order", options->order, "Order n of the Cayley map (and of the rodrigues output)")
      ->check(CLI::Range(1, CayleyOrder::kMaxOrder))
      ->capture_default_str();
  sub->add_option("--to", options->to, "Output parameterizations, comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember(wire::enum_name_list<json::Form>()))
      ->capture_default_str();
  sub->add_option(
      "--initial", options->initial,
      "Initial pose of every body, a pose object in any form, e.g. '{\"matrix\":[...]}' (default identity)");
  sub->add_option("--max-step", options->max_step_s, "Longest integration step, s (longer intervals are split)")
      ->capture_default_str();
  sub->add_option("--gap-policy", options->gap_policy, "A gap over --max-gap-ns: " + wire::enum_help_text<GapPolicy>())
      ->check(CLI::IsMember(wire::enum_name_list<GapPolicy>()))
      ->capture_default_str();
  sub->add_option("--max-gap-ns", options->max_gap_ns, "Longest gap between two samples of a body, ns")
      ->capture_default_str();
  sub->add_option("--history-s", options->history.history_s,
                  "Retained history per body, s (set poses inside it rewind; 0: none)")
      ->capture_default_str();
  sub->add_option("--reorder-window-s", options->history.reorder_window_s,
                  "A sample this late (s) is put in stamp order (0: off)")
      ->capture_default_str();
  sub->add_option("--input", options->input,
                  "Read the twists and set poses of an MCAP recording (dualpose record) instead of stdin")
      ->check(CLI::ExistingFile);
  sub->callback([options, sub] {
    for (const CLI::Option* o : sub->get_options())
      if (o->count() > 0) options->given.insert(o->get_name());
    run_integrate(*options);
  });
}

}  // namespace dualpose::cli
