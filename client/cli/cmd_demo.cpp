// dualpose demo [--duration S] [--bodies N] [--rate HZ] [--web-port PORT]
//
// The README's first command: starts dualposed (found next to this binary) with its Foxglove
// server and web view on --web-port, a coning twist source (`dualpose send --motion coning`) and
// a live view of the poses (`echo --live`), all on the loopback-only Cyclone DDS configuration of
// deploy/ (CYCLONEDDS_URI, unless already set), and stops everything cleanly on Ctrl-C or after
// --duration.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cmd_echo.hpp"
#include "cli/commands.hpp"
#include "cli/transport.hpp"
#include "process/child_process.hpp"
#include "process/stop_signal.hpp"

namespace dualpose::cli {

namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  double duration_s = 0.0;  // 0: until Ctrl-C
  int bodies = 3;
  double rate_hz = 100.0;
  std::optional<std::uint32_t> domain;  // nullopt: CYCLONEDDS_URI's domain, else 0
  int web_port = 8765;                  // dualposed --foxglove PORT; 0: no web view
  std::string log = (fs::temp_directory_path() / "dualposed-demo.log").string();
};

/// The loopback-only configuration: the repository's deploy/ seen from build/bin, or the
/// installed share/dualpose/.
std::string find_loopback_config(const fs::path& exe_dir) {
  for (const fs::path& p :
       {exe_dir / "../../deploy/cyclonedds-loopback.xml", exe_dir / "../share/dualpose/cyclonedds-loopback.xml"})
    if (fs::exists(p)) return fs::canonical(p).string();
  throw std::runtime_error("cannot find deploy/cyclonedds-loopback.xml next to " + exe_dir.string() +
                           " (set CYCLONEDDS_URI to a Cyclone DDS configuration to run the demo elsewhere)");
}

int run_demo(const DemoOptions& options) {
  process::install_stop_handlers();
  const fs::path exe_dir = process::executable_dir();
  const std::string service = (exe_dir / "dualposed").string(), self = (exe_dir / "dualpose").string();
  if (!fs::exists(service)) throw std::runtime_error("cannot find " + service + " (build the dualposed target)");
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) {
    std::fprintf(stderr, "dualpose demo: CYCLONEDDS_URI=%s (already set)\n", uri);
  } else {
    const std::string uri_value = "file://" + find_loopback_config(exe_dir);
    ::setenv("CYCLONEDDS_URI", uri_value.c_str(), 1);  // for this process and both children
    std::fprintf(stderr, "dualpose demo: CYCLONEDDS_URI=%s (loopback only)\n", uri_value.c_str());
  }
  std::fprintf(stderr, "dualpose demo: dualposed logs to %s\n", options.log.c_str());

  process::ChildProcess::Options quiet_child;
  quiet_child.stdin_path = "/dev/null";
  quiet_child.stderr_path = options.log;
  std::vector<std::string> domain_args;
  if (options.domain) domain_args = {"--domain", std::to_string(*options.domain)};
  std::vector<std::string> daemon_argv{service};
  daemon_argv.insert(daemon_argv.end(), domain_args.begin(), domain_args.end());
  if (options.web_port > 0) {
    daemon_argv.insert(daemon_argv.end(), {"--foxglove", std::to_string(options.web_port)});
    std::fprintf(stderr, "dualpose demo: web view http://127.0.0.1:%d/ (Foxglove: open connection ws://127.0.0.1:%d)\n",
                 options.web_port, options.web_port);
  }
  process::ChildProcess daemon(daemon_argv, quiet_child);

  process::ChildProcess::Options source_child;
  source_child.stdin_path = source_child.stdout_path = source_child.stderr_path = "/dev/null";
  std::vector<std::string> source_argv{self,
                                       "send",
                                       "--motion",
                                       "coning",
                                       "--bodies",
                                       std::to_string(options.bodies),
                                       "--rate",
                                       std::to_string(options.rate_hz),
                                       "--wait-readers",
                                       "1",
                                       "--quiet"};
  source_argv.insert(source_argv.end(), domain_args.begin(), domain_args.end());
  process::ChildProcess source(source_argv, source_child);

  EchoOptions view;
  view.topic = wire::to_string(wire::PoseKind::PositionQuaternion);
  view.live = true;
  view.duration_s = options.duration_s;
  view.transport.domain = options.domain;
  int status = run_echo(view);  // returns on Ctrl-C (which the children get too) or after --duration

  const auto grace = std::chrono::seconds(5);
  const int source_status = source.stop(grace), daemon_status = daemon.stop(grace);
  std::fprintf(stderr, "dualpose demo: stopped (dualposed exit %d, source exit %d)\n", daemon_status, source_status);
  if (daemon_status != 0 || source_status != 0) {
    std::fprintf(stderr, "dualpose demo: see %s\n", options.log.c_str());
    status = status ? status : 1;
  }
  return status;
}

}  // namespace

void register_demo(CLI::App& app) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* sub = app.add_subcommand(
      "demo", "Run dualposed, a coning twist source and a live pose view on loopback-only DDS (Ctrl-C stops)");
  sub->add_option("--duration", options->duration_s, "Seconds to run (0: until Ctrl-C)")->check(CLI::NonNegativeNumber);
  sub->add_option("--bodies", options->bodies, "Bodies of the coning source")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--rate", options->rate_hz, "Samples per second per body")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_domain_option(*sub, options->domain);
  sub->add_option("--log", options->log, "dualposed's log file")->capture_default_str();
  sub->add_option("--web-port", options->web_port, "Port of dualposed's web view and Foxglove server (0: off)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->callback([options] {
    if (const int status = run_demo(*options)) throw CLI::RuntimeError(status);
  });
}

}  // namespace dualpose::cli
