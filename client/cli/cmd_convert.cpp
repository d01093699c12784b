// dualpose convert --to NAME[,NAME...] [--order n] [--all-branches]   (docs/protocol.md §CLI)
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/jsonl.hpp"
#include "json/pose_json.hpp"

namespace dualpose::cli {

namespace {

struct ConvertOptions {
  std::vector<std::string> to;
  int order = 2;
  bool all_branches = false;
};

/// CLI11 check: a parameterization name of docs/protocol.md §JSON forms.
std::string check_form_name(const std::string& name) {
  if (json::form_from_name(name)) return {};
  return "unknown parameterization \"" + name + "\" (expected one of " + json::form_names() + ")";
}

void run_convert(const ConvertOptions& options) {
  std::vector<json::Form> forms;
  for (const std::string& name : options.to) forms.push_back(*json::form_from_name(name));
  const CayleyOrder order(options.order);
  run_json_lines_or_fail("convert", [&](const json::Json& input) -> std::optional<json::Json> {
    const Pose pose = json::pose_from_json(input);
    json::Json out = json::Json::object();
    for (json::Form form : forms) out[std::string(json::form_name(form))] = json::pose_to_json(pose, form, order);
    if (options.all_branches) out["rodrigues_branches"] = json::rodrigues_branches_to_json(pose, order);
    return out;
  });
}

}  // namespace

void register_convert(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert poses (one JSON object a line, e.g. {\"matrix\":[...]}) into other parameterizations");
  CLI::Option* to =
      sub->add_option("--to", options->to, "Output parameterizations, comma-separated: " + json::form_names())
          ->delimiter(',')
          ->check(CLI::Validator(check_form_name, "NAME[,NAME...]", "parameterization name"));
  sub->add_option("--order", options->order, "Order n of the rodrigues output")
      ->check(CLI::Range(1, CayleyOrder::kMaxOrder));
  CLI::Option* all =
      sub->add_flag("--all-branches", options->all_branches, "Add \"rodrigues_branches\": the n branches k = 0..n-1");
  sub->callback([options, to, all] {
    if (to->count() == 0 && all->count() == 0) throw CLI::RequiredError("--to (or --all-branches)");
    run_convert(*options);
  });
}

}  // namespace dualpose::cli
