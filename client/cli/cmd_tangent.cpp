// dualpose tangent --order n   (docs/protocol.md §CLI)
#include <memory>

#include "cli/commands.hpp"
#include "cli/jsonl.hpp"
#include "dualpose/tangent.hpp"
#include "json/pose_json.hpp"
#include "json/primitives.hpp"

namespace dualpose::cli {

namespace {

/// {"vector":{"primal":[3],"dual":[3]}} -> {"S":{..},"T":{..}} (docs/math.md §Tangent, Condurache eq. 8-10, space
/// frame). S is null where it is singular (q_n(s) = 0, a full turn of the chart); T is always defined.
json::Json tangent_line(const json::Json& input, const CayleyOrder& order) {
  json::expect_keys(input, {"vector"}, "");
  const DualVector v = json::read_dual_vector(json::member(input, "vector", ""), "vector");
  const std::optional<DualTensor> s = tangent_s(v, order);
  return json::Json{{"S", s ? json::dual_tensor_to_json(*s) : json::Json(nullptr)},
                    {"T", json::dual_tensor_to_json(tangent_t(v, order))}};
}

}  // namespace

void register_tangent(CLI::App& app) {
  auto order = std::make_shared<int>(2);
  CLI::App* sub = app.add_subcommand(
      "tangent", "The tensors S and T of a Rodrigues dual vector (input {\"vector\":{\"primal\":[3],\"dual\":[3]}})");
  sub->add_option("--order", *order, "Order n of the Rodrigues vectors")
      ->required()
      ->check(CLI::Range(1, CayleyOrder::kMaxOrder));
  sub->callback([order] {
    const CayleyOrder n(*order);
    run_json_lines_or_fail(
        "tangent", [&n](const json::Json& input) -> std::optional<json::Json> { return tangent_line(input, n); });
  });
}

}  // namespace dualpose::cli
