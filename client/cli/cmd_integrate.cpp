// dualpose integrate [--method M] [--hold H] [--order n] [--to NAME,...] [--initial POSE_JSON]
//                    [--max-step S] [--gap-policy reset|hold] [--max-gap-ns N]
//                    [--history-s S] [--reorder-window-s S] [--input FILE.mcap]  (docs/protocol.md §CLI)
//
// Twist samples in (docs/protocol.md §Twist samples), one pose out after each accepted sample:
// {"body":..,"stamp_ns":..,"seq":..,NAME:..}; a line that fails prints {"error":"..."}. The
// computation, line by line, is integrate/offline_integration.hpp's (shared with the Python
// module). --input FILE.mcap reads a recording's twists and set poses instead of stdin
// (docs/mcap.md): each message becomes the line it stands for, in log-time order, and runs the
// same code.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/commands.hpp"
#include "cli/jsonl.hpp"
#include "integrate/offline_integration.hpp"
#include "mcap/reader.hpp"
#include "recording/inputs.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::cli {

namespace {

void run_integrate(const integrate::Options& options, const std::string& input_file) {
  std::optional<integrate::OfflineIntegration> integration;
  try {
    integration.emplace(options);
  } catch (const integrate::OptionError& e) {
    throw CLI::ValidationError(e.option(), e.what());
  }
  const LineHandler handler = [&](const json::Json& input) { return integration->line(input); };
  if (input_file.empty()) return run_json_lines_or_fail("integrate", handler);
  mcap::Reader reader(input_file);
  bool failed = false;
  recording::for_each_input(reader, [&](const json::Json& line, const std::string& where) {
    failed = !run_json_input(line, std::cout, std::cerr, "integrate", where, handler) || failed;
  });
  if (failed) throw CLI::RuntimeError(1);
}

}  // namespace

void register_integrate(CLI::App& app) {
  auto options = std::make_shared<integrate::Options>();
  auto input = std::make_shared<std::string>();  // an MCAP recording instead of stdin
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
  sub->add_option("--input", *input,
                  "Read the twists and set poses of an MCAP recording (dualpose record) instead of stdin")
      ->check(CLI::ExistingFile);
  sub->callback([options, input, sub] {
    for (const CLI::Option* o : sub->get_options())
      if (o->count() > 0) options->given.insert(o->get_name());
    run_integrate(*options, *input);
  });
}

}  // namespace dualpose::cli
