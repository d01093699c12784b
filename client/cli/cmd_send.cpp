// dualpose send [--motion screw|coning|two-screw --rate HZ --bodies N --duration S | < twists.jsonl]
//               [--wait-readers N] [--depth N] [--history keep-last|keep-all]
//               [--durability transient-local|volatile] [--transport dds] [--domain D] [--prefix P]
//
// Publishes twist samples on <prefix>twist: either the JSON lines of stdin (docs/protocol.md
// §Twist samples, through the client/json twist codec; a bad line prints {"error":..} and is skipped), or
// a built-in motion sampled in real time. A progress line goes to stderr once a second; at the end,
// on DDS, the longest write and how far the writes fell behind the --rate schedule: what a reader
// that does not acknowledge (a killed one, until its lease ends) costs a keep-all writer.
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.hpp"
#include "cli/jsonl.hpp"
#include "cli/transport.hpp"
#include "dds/twist_publisher.hpp"
#include "json/twist_json.hpp"
#include "motions/reference_motions.hpp"
#include "process/stop_signal.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct SendOptions {
  TransportOptions transport;
  std::string motion;      // empty: stdin
  double rate_hz = 100.0;  // per body (motion); stdin: 0 = as fast as possible
  bool rate_given = false;
  int bodies = 1;
  double duration_s = 0.0;  // 0: until Ctrl-C
  std::uint64_t count = 0;  // samples per body (motion); 0: no limit
  std::string name;         // body name (prefix with --bodies > 1); default the motion's name
  int wait_readers = 0;
  double wait_timeout_s = 30.0;
  std::int32_t depth = dds::kDefaultTwistDepth;
  dds::Durability durability = dds::Durability::TransientLocal;
  dds::History history = dds::History::KeepLast;
  bool quiet = false;
};

/// A built-in motion: the body-frame twist at time t (s) of body number i.
struct Motion {
  virtual ~Motion() = default;
  virtual DualVector body_twist(double t, int body) const = 0;
};

/// A constant screw: 0.25 turn/s about a body axis with 0.1 m/rad pitch, plus a drift along x.
struct ScrewMotionSource final : Motion {
  DualVector body_twist(double, int body) const override {
    const double w = 2.0 * kPi * 0.25 * (1.0 + 0.1 * body);
    return {Eigen::Vector3d(0.0, 0.0, w), Eigen::Vector3d(0.2, 0.0, 0.1 * w)};
  }
};
/// motions::ConingMotion, each body a little later in phase.
struct ConingMotionSource final : Motion {
  motions::ConingMotion coning{0.3, 2.0 * kPi * 0.5, 0.5};
  DualVector body_twist(double t, int body) const override { return coning.body_twist(t + 0.1 * body); }
};
/// motions::TwoScrewMotion (two composed screws), each body a little later.
struct TwoScrewMotionSource final : Motion {
  motions::TwoScrewMotion screws;
  DualVector body_twist(double t, int body) const override { return screws.body_twist(t + 0.1 * body); }
};

std::unique_ptr<Motion> make_motion(const std::string& name) {
  if (name == "screw") return std::make_unique<ScrewMotionSource>();
  if (name == "coning") return std::make_unique<ConingMotionSource>();
  if (name == "two-screw") return std::make_unique<TwoScrewMotionSource>();
  throw std::invalid_argument("unknown motion " + name);
}

std::string fmt_seconds(Clock::duration d) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", std::chrono::duration<double>(d).count());
  return text;
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The once-a-second progress line on stderr (rewritten in place on a terminal).
class Progress {
 public:
  Progress(bool quiet, const TwistOutput& out) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) == 1), out_(out) {}
  void tick(std::uint64_t sent, std::size_t bodies, bool force = false) {
    const auto now = Clock::now();
    if (quiet_ || (!force && now < next_)) return;
    const double dt = std::chrono::duration<double>(now - last_).count();
    const double rate = dt > 0 ? static_cast<double>(sent - last_sent_) / dt : 0.0;
    std::fprintf(stderr, "%sdualpose send: %llu samples, %zu bodies, %.1f samples/s, %d reader(s)%s", tty_ ? "\r" : "",
                 static_cast<unsigned long long>(sent), bodies, rate, out_.matched_readers(), tty_ ? "   " : "\n");
    std::fflush(stderr);
    last_ = now, last_sent_ = sent, next_ = now + std::chrono::seconds(1);
  }
  void done(std::uint64_t sent, std::size_t bodies) {
    tick(sent, bodies, true);
    if (!quiet_ && tty_) std::fputc('\n', stderr);
  }

 private:
  bool quiet_, tty_;
  const TwistOutput& out_;
  Clock::time_point last_ = Clock::now(), next_ = last_ + std::chrono::seconds(1);
  std::uint64_t last_sent_ = 0;
};

void wait_for_readers(const SendOptions& options, const TwistOutput& out) {
  if (options.wait_readers <= 0) return;
  const auto timeout =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options.wait_timeout_s));
  if (!out.wait_for_readers(options.wait_readers, timeout))
    throw std::runtime_error("no " + std::to_string(options.wait_readers) + " matched reader(s) after " +
                             std::to_string(options.wait_timeout_s) + " s (is dualposed running on this domain?)");
}

/// How far a paced sender fell behind its schedule: a write that waits for a reader holds every
/// sample after it back, and a writer that waits 100 ms a write, write after write, is as stalled
/// as one that waits once for as long (Cyclone's throttled keep-all writer does the former).
class Schedule {
 public:
  /// A sample due at `due` was written now.
  void written(Clock::time_point due) { behind_ = std::max(behind_, Clock::now() - due); }
  Clock::duration behind() const { return behind_; }

 private:
  Clock::duration behind_{0};
};

/// Stdin: one twist sample a line, paced at --rate when given. How far it fell behind (paced only).
std::optional<Clock::duration> send_stdin(const SendOptions& options, TwistOutput& out) {
  Progress progress(options.quiet, out);
  std::uint64_t sent = 0;
  std::vector<std::string> bodies_seen;  // for the progress line only (small inputs)
  const auto period =
      options.rate_hz > 0
          ? std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.rate_hz))
          : Clock::duration::zero();
  auto next = Clock::now();
  Schedule schedule;
  const int status =
      run_json_lines(std::cin, std::cout, std::cerr, "send", [&](const json::Json& input) -> std::optional<json::Json> {
        if (process::stop_requested()) throw std::runtime_error("interrupted");
        const json::BodyTwistSample in = json::twist_sample_from_json(input);
        const auto due = next;
        if (period > Clock::duration::zero()) std::this_thread::sleep_until(next), next += period;
        out.publish(in.body, in.sample);
        schedule.written(due);
        ++sent;
        if (bodies_seen.size() < 10000 &&
            std::find(bodies_seen.begin(), bodies_seen.end(), in.body) == bodies_seen.end())
          bodies_seen.push_back(in.body);
        progress.tick(sent, bodies_seen.size());
        return std::nullopt;
      });
  progress.done(sent, bodies_seen.size());
  if (status != 0) throw CLI::RuntimeError(status);
  if (period == Clock::duration::zero()) return std::nullopt;
  return schedule.behind();
}

/// A built-in motion in real time: every body sampled at --rate, stamps from the wall clock. How
/// far it fell behind.
Clock::duration send_motion(const SendOptions& options, TwistOutput& out) {
  const std::unique_ptr<Motion> motion = make_motion(options.motion);
  std::vector<std::string> names;
  const std::string base = options.name.empty() ? options.motion : options.name;
  for (int i = 0; i < options.bodies; ++i) names.push_back(options.bodies == 1 ? base : base + "-" + std::to_string(i));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.rate_hz));
  const auto start = Clock::now();
  const std::int64_t start_ns = wall_ns();
  const auto end =
      options.duration_s > 0
          ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.duration_s))
          : Clock::time_point::max();
  Progress progress(options.quiet, out);
  std::uint64_t sent = 0;
  auto next = start;
  Schedule schedule;
  for (std::uint64_t seq = 1; !process::stop_requested() && (options.count == 0 || seq <= options.count); ++seq) {
    const auto now = Clock::now();
    if (now >= end) break;
    const std::int64_t stamp = start_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(next - start).count();
    const double t = static_cast<double>(stamp - start_ns) * 1e-9;
    for (int i = 0; i < options.bodies; ++i) {
      out.publish(names[static_cast<std::size_t>(i)], TwistSample{stamp, seq, Frame::Body, motion->body_twist(t, i)});
      ++sent;
    }
    schedule.written(next);
    progress.tick(sent, names.size());
    next += period;
    if (next > Clock::now()) std::this_thread::sleep_until(std::min(next, end));
  }
  progress.done(sent, names.size());
  return schedule.behind();
}

void run_send(SendOptions options) {
  process::install_stop_handlers();
  if (options.motion.empty() && !options.rate_given) options.rate_hz = 0.0;
  if (!options.motion.empty() && !(options.rate_hz > 0))
    throw CLI::ValidationError("--rate", "must be positive with --motion");
  const std::unique_ptr<TwistOutput> out =
      open_twist_output(options.transport, options.depth, options.durability, options.history);
  wait_for_readers(options, *out);
  const std::optional<Clock::duration> behind =
      options.motion.empty() ? send_stdin(options, *out) : send_motion(options, *out);
  // Deleting the writer drops what a slow reader has not acknowledged yet.
  if (!out->wait_for_acks(std::chrono::seconds(10)) && !options.quiet)
    std::fprintf(stderr, "dualpose send: not every reader acknowledged every sample within 10 s\n");
  const std::optional<WriteStalls> stalls = out->write_stalls();
  if (!stalls || options.quiet) return;
  const std::string schedule =
      behind ? ", behind schedule " + fmt_seconds(*behind) + " s at most" : std::string(" (unpaced)");
  std::fprintf(stderr, "dualpose send: longest write %s s%s, %llu writes waited for room in the history, %s s in all\n",
               fmt_seconds(stalls->longest).c_str(), schedule.c_str(),
               static_cast<unsigned long long>(stalls->retried_writes), fmt_seconds(stalls->retried_time).c_str());
}

}  // namespace

void register_send(CLI::App& app) {
  auto options = std::make_shared<SendOptions>();
  CLI::App* sub = app.add_subcommand(
      "send", "Publish twist samples: JSON lines from stdin (docs/protocol.md), or a built-in motion (--motion)");
  add_transport_options(*sub, options->transport);
  sub->add_option("--motion", options->motion, "Built-in motion instead of stdin (body-frame twists)")
      ->check(CLI::IsMember({"screw", "coning", "two-screw"}));
  CLI::Option* rate =
      sub->add_option("--rate", options->rate_hz,
                      "Samples per second per body (stdin: pace the lines; default as fast as possible)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  sub->add_option("--bodies", options->bodies, "Number of bodies (--motion); named NAME-0 .. NAME-(N-1) when N > 1")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  sub->add_option("--duration", options->duration_s, "Seconds to run (--motion; 0: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--count", options->count, "Samples per body, then stop (--motion; 0: no limit)");
  sub->add_option("--name", options->name, "Body name (--motion; default the motion's name)");
  sub->add_option("--wait-readers", options->wait_readers,
                  "Wait for N matched twist readers (e.g. dualposed) before sending")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--wait-timeout", options->wait_timeout_s, "Seconds --wait-readers waits before failing")
      ->capture_default_str();
  sub->add_option("--depth", options->depth,
                  "Writer keep-last depth per body (with --history keep-all: what a (re)joining reader replays); to "
                  "lose nothing across a network cut, at least the rate per body times the cut (docs/deployment.md "
                  "§When the network fails)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  sub->add_option(
         "--history", options->history,
         "What the writer keeps per body until every reader acknowledged it: " + wire::enum_help_text<dds::History>() +
             ". dualposed's participant lease is dds.liveliness_lease_s when set (else 10 s)")
      ->transform(CLI::CheckedTransformer(wire::enum_name_map<dds::History>()))
      ->capture_default_str();
  sub->add_option("--durability", options->durability,
                  "transient-local: a dualposed that restarts (or joins) replays the last --depth samples of each "
                  "body (docs/state-and-recovery.md); volatile: samples sent while it is down are lost")
      ->transform(CLI::CheckedTransformer(wire::enum_name_map<dds::Durability>()))
      ->capture_default_str();
  sub->add_flag("--quiet,-q", options->quiet, "No progress line, nor the longest write at the end");
  sub->callback([options, rate] {
    SendOptions o = *options;
    o.rate_given = rate->count() > 0;
    run_send(o);
  });
}

}  // namespace dualpose::cli
