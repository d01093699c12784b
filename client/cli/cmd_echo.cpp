// dualpose echo [--topic NAME] [--body B] [--order n] [--count K] [--timeout S] [--live]
//               [--transport dds] [--domain D] [--prefix P]
//
// Prints received poses as JSON lines {"body":..,"stamp_ns":..,"seq":..,NAME:{...}}, the shape
// `dualpose integrate --to NAME` prints (docs/protocol.md §CLI), or, with --live, a table of the
// bodies with their rates, refreshed in place on a terminal.
#include "cli/cmd_echo.hpp"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/commands.hpp"
#include "process/stop_signal.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::cli {

namespace {

using Clock = std::chrono::steady_clock;

/// Per-body state of the live table.
struct BodyRow {
  std::uint64_t count = 0, seq = 0;
  std::int64_t stamp_ns = 0;
  std::deque<Clock::time_point> recent;  // arrivals within the last second (the rate)
  std::optional<Pose> pose;
  std::string value;  // compact JSON when the kind has no pose
};

class LiveTable {
 public:
  explicit LiveTable(const std::string& topic) : topic_(topic), tty_(::isatty(STDOUT_FILENO) == 1) {}
  void add(const ReceivedPose& p, Clock::time_point now) {
    BodyRow& row = rows_[p.order ? p.body + " (n=" + std::to_string(p.order) + ")" : p.body];
    ++row.count, ++total_;
    row.seq = p.seq, row.stamp_ns = p.stamp_ns, row.pose = p.pose;
    if (!p.pose) row.value = p.value.dump();
    row.recent.push_back(now);
  }
  void draw(Clock::time_point now, std::int32_t writers) {
    constexpr std::size_t kMaxRows = 20;
    std::string out;
    if (tty_) out += "\033[H\033[J";  // home, clear: refresh in place
    char line[256];
    std::snprintf(line, sizeof line, "dualpose echo --live: %s, %zu bodies, %llu poses, %d writer(s)  (Ctrl-C stops)\n",
                  topic_.c_str(), rows_.size(), static_cast<unsigned long long>(total_), writers);
    out += line;
    std::snprintf(line, sizeof line, "%-24s %10s %9s %8s  %-26s %8s\n", "body", "seq", "rate Hz", "count",
                  "position (m)", "angle deg");
    out += line;
    std::size_t shown = 0;
    for (auto& [name, row] : rows_) {
      while (!row.recent.empty() && now - row.recent.front() > std::chrono::seconds(1)) row.recent.pop_front();
      if (shown++ == kMaxRows) continue;
      std::string detail;
      if (row.pose) {
        const Eigen::Vector3d x = row.pose->position();
        const Eigen::Quaterniond q = row.pose->rotation();
        const double angle = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())) * 180.0 / kPi;
        std::snprintf(line, sizeof line, "%8.3f %8.3f %8.3f  %8.2f", x.x(), x.y(), x.z(), angle);
        detail = line;
      } else {
        detail = row.value.substr(0, 60);
      }
      std::snprintf(line, sizeof line, "%-24.24s %10llu %9zu %8llu  %s\n", name.c_str(),
                    static_cast<unsigned long long>(row.seq), row.recent.size(),
                    static_cast<unsigned long long>(row.count), detail.c_str());
      out += line;
    }
    if (shown > kMaxRows) out += "... and " + std::to_string(shown - kMaxRows) + " more\n";
    if (!tty_) out += "\n";
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
  }

 private:
  std::string topic_;
  bool tty_;
  std::map<std::string, BodyRow> rows_;
  std::uint64_t total_ = 0;
};

json::Json line_of(const ReceivedPose& p, const std::string& topic) {
  json::Json out{{"body", p.body}, {"stamp_ns", p.stamp_ns}, {"seq", p.seq}};
  out[topic] = p.value;
  return out;
}

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

int run_echo(const EchoOptions& options) {
  const std::optional<wire::PoseKind> kind = parse_enum<wire::PoseKind>(options.topic);
  if (!kind) throw std::invalid_argument("unknown topic " + options.topic);
  const std::unique_ptr<PoseInput> in = open_pose_input(options.transport, *kind);
  const auto start = Clock::now();
  const auto deadline = [&](double s) { return s > 0 ? start + seconds(s) : Clock::time_point::max(); };
  const auto timeout_at = deadline(options.timeout_s), duration_at = deadline(options.duration_s);
  LiveTable table(options.topic);
  auto next_draw = start;
  bool matched = false;
  std::uint64_t printed = 0;
  while (!process::stop_requested()) {
    const auto now = Clock::now();
    if (now >= timeout_at || now >= duration_at) break;
    if (!matched && in->matched_writers() > 0) {
      matched = true;
      if (!options.quiet && !options.live)
        std::fprintf(stderr, "dualpose echo: matched %d writer(s) on %s\n", in->matched_writers(),
                     options.topic.c_str());
    }
    if (options.live && now >= next_draw) {
      table.draw(now, in->matched_writers());
      next_draw = now + std::chrono::milliseconds(500);
    }
    const std::optional<ReceivedPose> pose = in->wait(std::chrono::milliseconds(matched ? 100 : 10));
    if (!pose) continue;
    if (!options.body.empty() && pose->body != options.body) continue;
    if (options.order != 0 && pose->order != 0 && pose->order != options.order) continue;
    if (options.live)
      table.add(*pose, Clock::now());
    else
      std::cout << line_of(*pose, options.topic).dump() << '\n' << std::flush;
    if (options.count != 0 && ++printed >= options.count) return 0;
  }
  if (options.count != 0 && !process::stop_requested()) {
    std::fprintf(stderr, "dualpose echo: %llu of %llu poses before the timeout\n",
                 static_cast<unsigned long long>(printed), static_cast<unsigned long long>(options.count));
    return 1;
  }
  return 0;
}

void register_echo(CLI::App& app) {
  auto options = std::make_shared<EchoOptions>();
  CLI::App* sub =
      app.add_subcommand("echo", "Print received poses as JSON lines (docs/protocol.md), or a live table (--live)");
  add_transport_options(*sub, options->transport);
  sub->add_option("--topic", options->topic, "Pose parameterization topic")
      ->check(CLI::IsMember(wire::enum_name_list<wire::PoseKind>()))
      ->capture_default_str();
  sub->add_option("--body", options->body, "Only this body");
  sub->add_option("--order", options->order, "rodrigues: only this order n")->check(CLI::Range(1, 16));
  sub->add_option("--count", options->count, "Exit after K poses (status 1 if --timeout comes first)");
  sub->add_option("--timeout", options->timeout_s, "Exit after S seconds")->check(CLI::NonNegativeNumber);
  sub->add_flag("--live", options->live, "A live table of the bodies with per-body rates");
  sub->add_flag("--quiet,-q", options->quiet, "No \"matched\" line on stderr");
  sub->callback([options] {
    process::install_stop_handlers();
    if (const int status = run_echo(*options)) throw CLI::RuntimeError(status);
  });
}

}  // namespace dualpose::cli
