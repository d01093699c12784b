#pragma once
/// @file integrate/offline_integration.hpp
/// The computation of `dualpose integrate` (docs/protocol.md §CLI), one input line at a time:
/// what the CLI's subcommand and the Python module (`dualpose.integrate`, `dualpose.Integrator`)
/// both run, so that they give the same poses bit for bit.
///
/// Each body has its own BodyTimeline, the very code the service runs on a live stream (sessions,
/// retained history, reorder window; every sample from one unknown writer, as on LCM); bodies are
/// independent and may be interleaved. A sample the body rejects fails its line
/// ("<body>: <reason>") and changes nothing (but may count towards a take-over, README "State and
/// recovery"). A line {"body":..,"stamp_ns":..,"set_pose":POSE_OBJECT} sets the body's pose at
/// that stamp as `dualpose set-pose` does; it outputs the corrected latest pose when the body had
/// started.

#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dualpose/body_timeline.hpp"
#include "dualpose/integrator.hpp"
#include "json/json_fwd.hpp"
#include "json/pose_json.hpp"

namespace dualpose::integrate {

/// The options of `dualpose integrate`, as the CLI's flags hold them (names as text).
struct Options {
  std::string method = to_string(IntegratorConfig{}.method);
  std::string hold = to_string(Hold::Linear);
  int order = 2;
  std::vector<std::string> to{std::string(json::form_name(json::Form::DualQuaternion))};
  std::string initial;  ///< a pose object as JSON text, e.g. {"matrix":[...]}; empty: identity
  double max_step_s = IntegratorConfig{}.max_step_s;
  std::string gap_policy = to_string(IntegratorConfig{}.gap_policy);
  std::int64_t max_gap_ns = IntegratorConfig{}.max_gap_ns;
  HistoryConfig history;
  std::set<std::string> given;  ///< the flags given ("--order", ...): a fault blames one of them
};

/// A bad option: `option()` is the flag at fault as the CLI names it ("--order", or a
/// configuration member no flag sets), what() the message without it.
class OptionError : public std::invalid_argument {
 public:
  OptionError(std::string option, const std::string& message)
      : std::invalid_argument(message), option_(std::move(option)) {}
  const std::string& option() const noexcept { return option_; }

 private:
  std::string option_;
};

/// The flag of each option of Options, in --help order (for the Python keyword arguments).
inline constexpr std::string_view kOptionFlags[] = {
    "--method",   "--hold",       "--order",      "--to",        "--initial",
    "--max-step", "--gap-policy", "--max-gap-ns", "--history-s", "--reorder-window-s"};

/// The bodies of one integration and their configuration. Not copyable nor movable: every body
/// keeps pointers to the configuration and the pool.
class OfflineIntegration {
 public:
  /// @throws OptionError for an option that is not usable (an unknown name, a fault of the
  /// integrator's or the history's configuration, an --initial that is not a pose)
  explicit OfflineIntegration(const Options& options);
  OfflineIntegration(const OfflineIntegration&) = delete;
  OfflineIntegration& operator=(const OfflineIntegration&) = delete;

  /// One input line (a twist sample or a set-pose line) -> its output line, or nothing (a set
  /// pose before the body's first sample). @throws json::InputError for a line that fails
  std::optional<json::Json> line(const json::Json& input);

  /// One twist sample of `body` (a name json::check_body_name accepts).
  /// @throws json::InputError("<body>: <status>") when the body rejects it (nothing changed)
  /// @return the accepted status
  SampleStatus push(const std::string& body, const TwistSample& sample);
  /// The body's pose at `stamp_ns` is `pose`. @throws json::InputError("<body>: <status>") when
  /// it is not applied @return Started (nothing to output), Applied or Rewound
  SetPoseStatus set_pose(const std::string& body, std::int64_t stamp_ns, const Pose& pose);

  /// The output line of a body: {"body","stamp_ns","seq", one member per --to form}.
  json::Json output(const std::string& body, const BodyTimeline& timeline) const;

  /// A body, nullptr if it has had no line yet.
  const BodyTimeline* find(const std::string& body) const;
  /// Every body's name, in no particular order.
  std::vector<std::string> body_names() const;

  const IntegratorConfig& config() const noexcept { return config_; }
  const CayleyOrder& order() const noexcept { return *order_; }

 private:
  BodyTimeline& body(const std::string& name);

  IntegratorConfig config_;
  HistoryConfig history_;
  const CayleyOrder* order_;
  std::vector<json::Form> forms_;
  HistoryPool pool_;  // declared before the bodies: they give their blocks back to it
  std::unordered_map<std::string, BodyTimeline> bodies_;
};

}  // namespace dualpose::integrate
