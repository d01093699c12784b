#pragma once
/// @file tests/mcap/mcap_process.hpp
/// What the MCAP process tests share (record_play_test.cpp, flight_recorder_test.cpp): a
/// recording read back by channel topic, its pose samples by body, and the fixture that runs
/// dualposed, `dualpose record`, `send` and `echo` inside tools/netns.sh.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dds/convert.hpp"
#include "harness.hpp"
#include "mcap/reader.hpp"
#include "recording/cdr.hpp"

namespace dualpose::it {

/// Every message of a recording, by channel topic, in the reader's (log time) order.
struct Recorded {
  mcap::Header header;
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> by_topic;
  std::map<std::string, std::string> schema_of;
  std::uint64_t messages = 0;
};

inline Recorded read_recording(const std::string& path) {
  mcap::Reader reader(path);
  Recorded r;
  r.header = reader.header();
  for (const auto& [id, c] : reader.channels())
    r.schema_of[c.topic] = c.schema_id != 0 ? reader.schemas().at(c.schema_id).name : "";
  reader.read_messages({}, [&](const mcap::MessageView& m) {
    r.by_topic[m.channel.topic].emplace_back(m.data.begin(), m.data.end());
    ++r.messages;
    return true;
  });
  return r;
}

/// Per body, the recorded samples of one pose topic, in order.
template <class Msg>
std::map<std::string, std::vector<Msg>> poses_by_body(const Recorded& r, const std::string& topic) {
  std::map<std::string, std::vector<Msg>> out;
  if (r.by_topic.count(topic) == 0) return out;
  for (const auto& bytes : r.by_topic.at(topic)) {
    const Msg m = recording::decode<Msg>(bytes);
    out[std::string(dds::key_view(m.body))].push_back(m);
  }
  return out;
}

/// Per body, the seq of each recorded twist of `r`, in order.
inline std::map<std::string, std::vector<std::uint64_t>> twist_seqs(const Recorded& r) {
  std::map<std::string, std::vector<std::uint64_t>> out;
  if (r.by_topic.count("dualpose/twist") == 0) return out;
  for (const auto& bytes : r.by_topic.at("dualpose/twist")) {
    const auto m = recording::decode<dualpose_msg_Twist>(bytes);
    out[std::string(dds::key_view(m.body))].push_back(m.seq);
  }
  return out;
}

/// Expects `seqs` to count up by one from `first`: no sample lost, none twice.
inline void expect_gapless(const std::vector<std::uint64_t>& seqs, std::uint64_t first, const std::string& what) {
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], first + i) << what << " at " << i;
}

inline std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// The MCAP process tests' fixture: the real dualposed, `dualpose record`, `send` and `echo`, each
/// test on the domain `first_domain` + its rank in its binary.
class McapProcessTest : public ProcessTest {
 protected:
  explicit McapProcessTest(std::uint32_t first_domain) : first_domain_(first_domain) {}
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + first_domain_;
  }
  std::string domain() const { return std::to_string(domain_); }

  /// `dualpose record FILE --domain D ARGS...`, returned once it has announced its topics.
  ChildProcess start_record(const std::string& file, const std::vector<std::string>& args, const std::string& name) {
    std::vector<std::string> full{"record", file, "--domain", domain()};
    full.insert(full.end(), args.begin(), args.end());
    ChildProcess p = start_cli(full, name);
    EXPECT_TRUE(wait_for_text(scratch_.path(name + ".err"), "recording", 20s))
        << read_text(scratch_.path(name + ".err"));
    return p;
  }
  /// `dualpose ARGS...` (no --domain added), to its end; its exit status.
  int run_cli(const std::vector<std::string>& args, const std::string& name, const std::string& in = "") {
    ChildProcess p = start_cli(args, name, in);
    return wait_exit(p, 60s, "dualpose " + args[0]);
  }
  /// Sends a file, once `readers` twist readers (dualposed and the recorders) are matched.
  void send_to(const std::string& input, int readers) {
    ChildProcess send =
        start_cli({"send", "--wait-readers", std::to_string(readers), "--rate", "3000", "--quiet"}, "send", input);
    ASSERT_EQ(wait_exit(send, 60s, "dualpose send"), 0) << read_text(scratch_.path("send.err"));
  }
  /// Waits until an echo of `topic` has seen `count` poses: the service has published them all.
  void wait_for_poses(ChildProcess& echo, const std::string& name) {
    ASSERT_EQ(wait_exit(echo, 60s, name), 0) << read_text(scratch_.path(name + ".err"));
    std::this_thread::sleep_for(500ms);  // the recorders read the same writers as the echo
  }
  /// A live run: dualposed, one recorder per entry of `recorder_args`, the samples of `input`
  /// (`samples` of them) sent; each recording's path.
  std::vector<std::string> record_live_run(const std::string& input, std::uint64_t samples,
                                           const std::vector<std::vector<std::string>>& recorder_args,
                                           int stop_signal = SIGINT) {
    ChildProcess service = start_service();
    std::vector<ChildProcess> recorders;
    std::vector<std::string> files;
    for (std::size_t i = 0; i < recorder_args.size(); ++i) {
      files.push_back(scratch_.path("live" + std::to_string(i) + ".mcap"));
      recorders.push_back(start_record(files.back(), recorder_args[i], "record" + std::to_string(i)));
    }
    ChildProcess echo = start_echo("position_quaternion", samples, "echo");
    send_to(input, 1 + static_cast<int>(recorders.size()));
    wait_for_poses(echo, "echo");
    for (std::size_t i = 0; i < recorders.size(); ++i) {
      recorders[i].signal(stop_signal);
      EXPECT_EQ(wait_exit(recorders[i], 20s, "dualpose record"), 0)
          << read_text(scratch_.path("record" + std::to_string(i) + ".err"));
    }
    EXPECT_EQ(service.stop(10s), 0);
    return files;
  }

 private:
  std::uint32_t first_domain_;
};

inline const std::vector<std::string> kBodies{"arm", "tool", "probe"};

}  // namespace dualpose::it
