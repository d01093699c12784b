// The service's flight recorder (`dualposed --record`, docs/mcap.md §Flight recorder) against the
// real dualposed, `dualpose send`, `set-pose`, `echo`, `integrate --input`, `mcap info` and
// `record --recover` over real Cyclone DDS (inside tools/netns.sh; they skip elsewhere): what the
// service integrated integrates offline to what it published; rotation keeps the newest complete
// files; a kill -9 leaves a file that is recovered; a bad configuration is one clear line.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "harness.hpp"
#include "mcap/recorder.hpp"
#include "mcap_process.hpp"
#include "service_counters.hpp"

namespace dualpose::it {
namespace {

/// Domains: 90 + the rank in this binary (record_play_test.cpp, another binary, has 80..; tests/integration/harness.hpp
/// lists every range).
class FlightRecorder : public McapProcessTest {
 protected:
  FlightRecorder() : McapProcessTest(90) {}

  /// dualposed --instance flight --record FILE ARGS..., once it runs.
  ChildProcess start_recording_service(const std::string& file, const std::vector<std::string>& args = {}) {
    std::vector<std::string> full{"--instance", "flight", "--record", file};
    full.insert(full.end(), args.begin(), args.end());
    ChildProcess service = start_service(full);
    EXPECT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "running:", 20s))
        << read_text(scratch_.path("dualposed.log"));
    return service;
  }
  /// The service's counters once it has received `twists` twists and recorded their messages (the
  /// twist, its pose, its frame: 3 each); a pose subscriber could miss poses (keep-last 1).
  Counters once_recorded(std::uint64_t twists) {
    return counters_of(
        domain_, "flight",
        [twists](const Counters& k) {
          return counter(k, "twists_received").value_or(0) == twists &&
                 counter(k, "recorder_messages").value_or(0) >= 3 * twists;
        },
        30s);
  }
  /// The JSON lines of a finished echo (or integrate): one per pose.
  std::vector<Json> lines_of(const std::string& name) { return read_json_lines(scratch_.path(name + ".out")); }
  /// The files of a rotating recording `base` on disk, by number.
  static std::map<int, std::string> numbered_files(const std::string& base) {
    std::map<int, std::string> out;
    for (int n = 1; n < 10000; ++n)
      if (const std::string p = mcap::Recorder::numbered_path(base, static_cast<std::uint64_t>(n));
          std::filesystem::exists(p))
        out.emplace(n, p);
    return out;
  }
};

/// Per body, the dual_quaternion lines of an echo or of integrate, in order.
std::map<std::string, std::vector<Json>> by_body(const std::vector<Json>& lines) {
  std::map<std::string, std::vector<Json>> out;
  for (const Json& l : lines)
    if (l.contains("dual_quaternion")) out[l.at("body").get<std::string>()].push_back(l);
  return out;
}

/// The numbers of a dual quaternion line, real then dual (w, x, y, z each).
std::vector<double> dq_numbers(const Json& line) {
  std::vector<double> v;
  for (const char* part : {"real", "dual"})
    for (const Json& x : line.at("dual_quaternion").at(part)) v.push_back(x.get<double>());
  return v;
}

std::vector<double> dq_numbers(const dualpose_msg_DualQuaternionPose& m) {
  const auto& r = m.pose.real;
  const auto& d = m.pose.dual;
  return {r.w, r.x, r.y, r.z, d.w, d.x, d.y, d.z};
}

// Three bodies' twists, a set pose of one of them, more twists: the file holds every twist and
// the set pose as the service integrated them and every pose it published; `integrate --input`
// over it prints the poses an echo of the service received (bit for bit for the bodies without a
// set pose; within 1e-12 after it, where integrate re-normalises the set pose's dual quaternion
// and the service takes it as sent); `mcap info` lists the channels; nothing was dropped.
TEST_F(FlightRecorder, IntegratingTheRecordingGivesThePosesTheServicePublished) {
  const std::string file = scratch_.path("flight.mcap");
  ChildProcess service = start_recording_service(file);
  // One sender for the whole run, fed through a FIFO: a second sender would be a new writer, whose
  // first sample starts a new session (docs/mcap.md §Flight recorder: the file does not hold writers).
  const std::string fifo = scratch_.path("twists.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // O_RDWR never blocks and lets the sender open it; O_CLOEXEC keeps it out of the children (a
  // writer left in one would keep the sender from its end of file).
  const int feed = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(feed, 0);
  const auto write_lines = [feed](const std::vector<Json>& lines) {
    std::string text;
    for (const Json& l : lines) text += l.dump() + "\n";
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(feed, text.data() + done, text.size() - done);
      ASSERT_GT(n, 0);
      done += static_cast<std::size_t>(n);
    }
  };
  // One echo for the whole run (a reader that joins later gets a catch-up: the latest poses again).
  ChildProcess echo = start_echo("dual_quaternion", 901, "echo");
  ChildProcess send = start_cli({"send", "--wait-readers", "1", "--rate", "3000", "--quiet"}, "send", fifo);
  write_lines(twist_stream(kBodies, 150, "space"));
  const Counters received = counters_of(
      domain_, "flight", [](const Counters& k) { return counter(k, "twists_received").value_or(0) >= 450; }, 20s);
  ASSERT_GE(counter(received, "twists_received").value_or(0), 450u);
  // Applied after the last twist: one more pose, published at once.
  const Json pose{{"position_quaternion", {{"position", {1.0, -2.0, 0.5}}, {"orientation", {0.6, 0.0, 0.8, 0.0}}}}};
  ChildProcess set =
      start_cli({"set-pose", "--body", "arm", "--pose", pose.dump(), "--stamp-ns", "1150500000"}, "set_pose");
  ASSERT_EQ(wait_exit(set, 30s, "dualpose set-pose"), 0) << read_text(scratch_.path("set_pose.err"));
  write_lines(twist_stream(kBodies, 150, "space", 151));
  ::close(feed);
  ASSERT_EQ(wait_exit(send, 60s, "dualpose send"), 0) << read_text(scratch_.path("send.err"));
  ASSERT_EQ(wait_exit(echo, 60s, "echo"), 0) << read_text(scratch_.path("echo.err"));

  const Counters c = counters_of(
      domain_, "flight", [](const Counters& k) { return counter(k, "recorder_messages").value_or(0) >= 3 * 900 + 1; },
      10s);
  EXPECT_EQ(counter(c, "recorder_dropped"), std::optional<std::uint64_t>(0));
  EXPECT_EQ(counter(c, "recorder_files"), std::optional<std::uint64_t>(1));
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
  EXPECT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "recorded: " + file, 1s));

  // The file is complete (its summary read) and holds what the service integrated and published.
  const Recorded r = read_recording(file);
  EXPECT_EQ(r.schema_of.at("dualpose/twist"), "dualpose::msg::Twist");
  EXPECT_EQ(r.schema_of.at("dualpose/set_pose"), "dualpose::msg::DualQuaternionPose");
  EXPECT_EQ(r.schema_of.at("dualpose/pose/dual_quaternion"), "dualpose::msg::DualQuaternionPose");
  EXPECT_EQ(r.schema_of.at("/dualpose/frames"), "foxglove.FrameTransforms");
  EXPECT_EQ(r.by_topic.at("dualpose/twist").size(), 900u);
  ASSERT_EQ(r.by_topic.at("dualpose/set_pose").size(), 1u);
  EXPECT_EQ(r.by_topic.at("/dualpose/frames").size(), 901u);
  const auto recorded = poses_by_body<dualpose_msg_DualQuaternionPose>(r, "dualpose/pose/dual_quaternion");

  ASSERT_EQ(run_cli({"integrate", "--input", file, "--to", "dual_quaternion"}, "integrate"), 0)
      << read_text(scratch_.path("integrate.err"));
  const auto published = by_body(lines_of("echo"));
  const auto integrated = by_body(lines_of("integrate"));
  for (const std::string& body : kBodies) {
    SCOPED_TRACE(body);
    const std::size_t n = body == "arm" ? 301 : 300;
    ASSERT_EQ(published.at(body).size(), n);
    ASSERT_EQ(integrated.at(body).size(), n);
    ASSERT_EQ(recorded.at(body).size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const Json& p = published.at(body)[i];
      const Json& g = integrated.at(body)[i];
      ASSERT_EQ(g.at("seq"), p.at("seq")) << i;
      ASSERT_EQ(g.at("stamp_ns"), p.at("stamp_ns")) << i;
      EXPECT_EQ(recorded.at(body)[i].seq, p.at("seq").get<std::uint64_t>()) << i;
      const std::vector<double> want = dq_numbers(p), got = dq_numbers(g), in_file = dq_numbers(recorded.at(body)[i]);
      for (std::size_t k = 0; k < want.size(); ++k) {
        EXPECT_EQ(bits(in_file[k]), bits(want[k])) << i << " " << k;  // the file holds what went out
        if (body == "arm")
          EXPECT_NEAR(got[k], want[k], 1e-12) << i << " " << k;
        else
          EXPECT_EQ(bits(got[k]), bits(want[k])) << i << " " << k;
      }
    }
  }

  ASSERT_EQ(run_cli({"mcap", "info", file}, "info"), 0) << read_text(scratch_.path("info.err"));
  const std::string info = read_text(scratch_.path("info.out"));
  for (const char* topic : {"dualpose/twist", "dualpose/set_pose", "dualpose/pose/dual_quaternion", "/dualpose/frames"})
    EXPECT_NE(info.find(topic), std::string::npos) << topic << "\n" << info;
  EXPECT_NE(info.find("900 msgs"), std::string::npos) << info;
}

// --record-max-bytes 16384 --record-keep 2: the run goes through several numbered files; the two
// newest are left, each complete and within the size, and together they hold the newest twists,
// gapless per body up to the last one sent.
TEST_F(FlightRecorder, RotationKeepsTheNewestFilesEachComplete) {
  const std::string base = scratch_.path("flight.mcap");
  ChildProcess service = start_recording_service(base, {"--record-max-bytes", "16384", "--record-keep", "2"});
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 400, "body"));
  send_file(input, 4000);
  const Counters c = once_recorded(1200);
  ASSERT_EQ(counter(c, "twists_received"), 1200u);
  const std::uint64_t begun = counter(c, "recorder_files").value_or(0);
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));

  const std::map<int, std::string> files = numbered_files(base);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_GE(begun, 4u);  // 3600 messages do not fit two 16 KiB files
  EXPECT_EQ(files.begin()->first + 1, files.rbegin()->first);
  EXPECT_EQ(static_cast<std::uint64_t>(files.rbegin()->first), begun);  // the newest two
  EXPECT_FALSE(std::filesystem::exists(base));
  std::map<std::string, std::vector<std::uint64_t>> seqs;
  for (const auto& [n, path] : files) {
    EXPECT_LE(std::filesystem::file_size(path), 16384u) << path;
    for (const auto& [body, s] : twist_seqs(read_recording(path)))  // indexed: the summary is there
      seqs[body].insert(seqs[body].end(), s.begin(), s.end());
  }
  for (const std::string& body : kBodies) {
    SCOPED_TRACE(body);
    const std::vector<std::uint64_t>& s = seqs.at(body);
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s.back(), 400u);
    EXPECT_GT(s.front(), 1u);  // the oldest files are gone
    expect_gapless(s, s.front(), body);
  }
}

// dualposed killed outright: the file has no summary and readers refuse it, naming --recover;
// `dualpose record --recover` rescues every chunk closed before the kill (one a second at most
// stays open): here, as the service had idled for 1.5 s, every twist, gapless per body.
TEST_F(FlightRecorder, AServiceKilledOutrightLeavesARecoverableFile) {
  const std::string file = scratch_.path("flight.mcap");
  ChildProcess service = start_recording_service(file);
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 200, "body"));
  send_file(input, 3000);
  ASSERT_EQ(counter(once_recorded(600), "twists_received"), 600u);
  std::this_thread::sleep_for(1500ms);  // past the recorder's chunk interval (1 s)
  service.signal(SIGKILL);
  EXPECT_EQ(service.wait_for(10s).value_or(0), 128 + SIGKILL);

  EXPECT_NE(run_cli({"mcap", "info", file}, "info"), 0);
  EXPECT_NE(read_text(scratch_.path("info.err")).find("--recover"), std::string::npos)
      << read_text(scratch_.path("info.err"));
  const std::string fixed = scratch_.path("fixed.mcap");
  ASSERT_EQ(run_cli({"record", "--recover", file, fixed}, "recover"), 0) << read_text(scratch_.path("recover.err"));
  const Recorded r = read_recording(fixed);
  ASSERT_EQ(r.by_topic.at("dualpose/twist").size(), 600u);
  EXPECT_EQ(r.by_topic.at("dualpose/pose/dual_quaternion").size(), 600u);
  const auto seqs = twist_seqs(r);
  EXPECT_EQ(seqs.size(), kBodies.size());
  for (const auto& [body, s] : seqs) expect_gapless(s, 1, body);
}

// A recording that cannot be made stops dualposed at start with one line naming the key and why:
// a directory that does not exist (exit 1, before any sample), and keys that make no sense
// together (exit 2, a configuration error).
TEST_F(FlightRecorder, ABadRecordConfigurationIsAClearErrorAtStart) {
  const std::string missing = scratch_.path("no/such/dir/flight.mcap");
  ChildProcess bad_dir = start_service({"--record", missing}, "bad_dir");
  EXPECT_EQ(wait_exit(bad_dir, 20s, "dualposed"), 1);
  const std::string why = read_text(scratch_.path("bad_dir.log"));
  EXPECT_NE(why.find("--record: cannot create " + missing + ": No such file or directory"), std::string::npos) << why;
  EXPECT_EQ(why.find("running:"), std::string::npos) << why;

  ChildProcess keep = start_service({"--record", scratch_.path("a.mcap"), "--record-keep", "3"}, "keep");
  EXPECT_EQ(wait_exit(keep, 20s, "dualposed"), 2);
  EXPECT_NE(read_text(scratch_.path("keep.log")).find("--record-keep: needs service.record_max_bytes > 0"),
            std::string::npos)
      << read_text(scratch_.path("keep.log"));

  ChildProcess small = start_service({"--record", scratch_.path("b.mcap"), "--record-max-bytes", "100"}, "small");
  EXPECT_EQ(wait_exit(small, 20s, "dualposed"), 2);
  EXPECT_NE(read_text(scratch_.path("small.log")).find("--record-max-bytes: must be in [4096, "), std::string::npos)
      << read_text(scratch_.path("small.log"));

  ChildProcess no_file = start_service({"--record-max-bytes", "65536"}, "no_file");
  EXPECT_EQ(wait_exit(no_file, 20s, "dualposed"), 2);
  EXPECT_NE(read_text(scratch_.path("no_file.log")).find("--record-max-bytes: needs service.record"), std::string::npos)
      << read_text(scratch_.path("no_file.log"));
}

}  // namespace
}  // namespace dualpose::it
