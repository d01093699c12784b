// dualpose play FILE.mcap [--topics T,...] [--rate R] [--loop] [--start S] [--duration S]
//               [--wait-readers N] [--wait-timeout S] [--domain D] [--quiet]
//
// Republishes a recording's messages on their DDS topics at the recorded pace (docs/mcap.md),
// each as its recorded bytes: by default the twists and set poses, so that a dualposed with the
// recording's configuration publishes the recorded poses again, bit for bit.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/transport.hpp"
#include "process/stop_signal.hpp"
#include "recording/player.hpp"

namespace dualpose::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct PlayCliOptions {
  std::string path;
  recording::PlayOptions play;
  std::optional<std::uint32_t> domain;
  int wait_readers = 0;
  double wait_timeout_s = 30.0;
  bool quiet = false;
};

void run_play(const PlayCliOptions& o) {
  if (o.play.rate < 0) throw CLI::ValidationError("--rate", "must be >= 0");
  process::install_stop_handlers();
  const dds::Participant participant(o.domain ? static_cast<dds_domainid_t>(*o.domain) : DDS_DOMAIN_DEFAULT);
  recording::Player player(participant, o.path, o.play);
  if (player.channels().empty()) throw std::runtime_error(o.path + ": nothing to play (no twist or set_pose channel)");
  if (!o.quiet)
    for (const recording::PlayedChannel& c : player.channels())
      std::fprintf(stderr, "dualpose play: %s -> DDS %s (%llu messages)\n", c.spec.channel_topic.c_str(),
                   c.spec.dds_topic.c_str(), static_cast<unsigned long long>(c.messages));
  if (o.wait_readers > 0 &&
      !player.wait_for_readers(o.wait_readers, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::duration<double>(o.wait_timeout_s))))
    throw std::runtime_error("no " + std::to_string(o.wait_readers) + " matched reader(s) after " +
                             std::to_string(o.wait_timeout_s) + " s (is dualposed running on this domain?)");
  const bool tty = !o.quiet && ::isatty(STDERR_FILENO) == 1;
  auto next = Clock::now();
  const std::uint64_t written =
      player.play([] { return process::stop_requested(); },
                  [&](std::uint64_t n) {
                    if (!tty || Clock::now() < next) return;
                    std::fprintf(stderr, "\rdualpose play: %llu messages   ", static_cast<unsigned long long>(n));
                    next = Clock::now() + std::chrono::seconds(1);
                  });
  if (tty) std::fputc('\n', stderr);
  // Deleting the writers drops what a slow reader has not acknowledged yet.
  if (!player.wait_for_acks(std::chrono::seconds(10)) && !o.quiet)
    std::fprintf(stderr, "dualpose play: not every reader acknowledged every message within 10 s\n");
  if (!o.quiet) std::fprintf(stderr, "dualpose play: %llu messages played\n", static_cast<unsigned long long>(written));
}

}  // namespace

void register_play(CLI::App& app) {
  auto o = std::make_shared<PlayCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "play", "Republish a recording (dualpose record) on DDS at its recorded pace, each message as recorded");
  sub->add_option("FILE", o->path, "The recording")->required()->check(CLI::ExistingFile);
  sub->add_option("--topics", o->play.topics,
                  "Channels to play, comma-separated, by name (twist, set_pose, pose/..., status, tf, ...) or channel "
                  "topic (default: twist and set_pose)")
      ->delimiter(',');
  sub->add_option("--rate", o->play.rate, "Speed factor (2: twice as fast; 0: as fast as possible)")
      ->capture_default_str();
  sub->add_flag("--loop", o->play.loop, "Start over at the end, until Ctrl-C");
  sub->add_option("--start", o->play.start_s, "Skip the first S seconds of the recording")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--duration", o->play.duration_s, "Play S seconds of it (0: to the end)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--wait-readers", o->wait_readers, "Wait for N matched readers on every topic before playing")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--wait-timeout", o->wait_timeout_s, "Seconds --wait-readers waits before failing")
      ->capture_default_str();
  add_domain_option(*sub, o->domain);
  sub->add_flag("--quiet,-q", o->quiet, "No messages on stderr");
  sub->callback([o] { run_play(*o); });
}

}  // namespace dualpose::cli
