// `dualpose record`, `play`, `integrate --input` and `mcap info` against the real dualposed over real
// Cyclone DDS (inside tools/netns.sh; they skip elsewhere). A live run of three bodies is recorded as
// it was on the wire; played into a fresh dualposed and recorded again, its poses come back bit for
// bit; a recorder killed outright is recovered; rotation splits a run into complete files.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>

#include "dds/convert.hpp"
#include "harness.hpp"
#include "mcap/reader.hpp"
#include "mcap/scan.hpp"
#include "mcap/sink.hpp"
#include "mcap/writer.hpp"
#include "mcap_process.hpp"
#include "recording/cdr.hpp"
#include "recording/sample_cdr.hpp"

namespace dualpose::it {
namespace {

/// Domains of this binary: 80 + the rank of a test in it (tests/integration/harness.hpp lists every range).
class Mcap : public McapProcessTest {
 protected:
  Mcap() : McapProcessTest(80) {}
};

// The recording holds every dualpose topic, each sample as sent (twists) or published (poses):
// the twists decode to the samples sent, the poses equal `dualpose integrate`'s to the last bit,
// and `integrate --input` prints exactly what integrate prints for the JSON lines that were sent.
TEST_F(Mcap, ALiveRunIsRecordedAsItWasOnTheWire) {
  const std::string input = scratch_.path("twists.jsonl");
  const std::vector<Json> sent = twist_stream(kBodies, 200, "body");
  write_json_lines(input, sent);
  const std::string file = record_live_run(input, sent.size(), {{"--chunk-size", "8KiB"}})[0];

  const Recorded r = read_recording(file);
  EXPECT_EQ(r.header.profile, "");
  EXPECT_EQ(r.header.library.rfind("dualpose ", 0), 0u);
  for (const char* topic : {"dualpose/twist", "dualpose/set_pose", "dualpose/pose/dual_quaternion",
                            "dualpose/pose/dual_tensor", "dualpose/pose/position_quaternion", "dualpose/pose/rodrigues",
                            "dualpose/pose/screw", "dualpose/status", "dualpose/status2", "/dualpose/frames"})
    EXPECT_EQ(r.schema_of.count(topic), 1u) << topic;
  EXPECT_EQ(r.schema_of.at("dualpose/twist"), "dualpose::msg::Twist");
  EXPECT_EQ(r.schema_of.at("/dualpose/frames"), "foxglove.FrameTransforms");

  // The twists: as sent, in order, with the CDR encapsulation header (XCDR1, little-endian).
  const auto& twists = r.by_topic.at("dualpose/twist");
  ASSERT_EQ(twists.size(), sent.size());
  std::map<std::string, std::vector<Json>> sent_by_body;
  for (const Json& s : sent) sent_by_body[s.at("body").get<std::string>()].push_back(s);
  std::map<std::string, std::size_t> next;
  for (const auto& bytes : twists) {
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(bytes[0], 0x00);
    EXPECT_EQ(bytes[1], 0x01);
    const auto m = recording::decode<dualpose_msg_Twist>(bytes);
    const std::string body(dds::key_view(m.body));
    const Json& s = sent_by_body.at(body).at(next[body]++);
    EXPECT_EQ(m.stamp_ns, s.at("stamp_ns").get<std::int64_t>());
    EXPECT_EQ(m.seq, s.at("seq").get<std::uint64_t>());
    EXPECT_EQ(bits(m.velocity.primal.x), bits(s.at("twist").at("primal")[0].get<double>()));
    EXPECT_EQ(bits(m.velocity.dual.z), bits(s.at("twist").at("dual")[2].get<double>()));
  }

  // The poses: every body's position_quaternion and dual_quaternion poses are integrate's, bitwise.
  const std::vector<Json> expected_pq = integrate_offline(input, {"--to", "position_quaternion,dual_quaternion"});
  std::map<std::string, std::vector<Json>> expected;
  for (const Json& e : expected_pq) expected[e.at("body").get<std::string>()].push_back(e);
  const auto pq = poses_by_body<dualpose_msg_PositionQuaternionPose>(r, "dualpose/pose/position_quaternion");
  const auto dq = poses_by_body<dualpose_msg_DualQuaternionPose>(r, "dualpose/pose/dual_quaternion");
  for (const std::string& body : kBodies) {
    ASSERT_EQ(pq.at(body).size(), expected.at(body).size()) << body;
    ASSERT_EQ(dq.at(body).size(), expected.at(body).size()) << body;
    for (std::size_t i = 0; i < expected.at(body).size(); ++i) {
      const Json& e = expected.at(body)[i];
      EXPECT_EQ(pq.at(body)[i].seq, e.at("seq").get<std::uint64_t>());
      const Json& p = e.at("position_quaternion");
      EXPECT_EQ(bits(pq.at(body)[i].position.y), bits(p.at("position")[1].get<double>())) << body << " " << i;
      EXPECT_EQ(bits(pq.at(body)[i].orientation.w), bits(p.at("orientation")[0].get<double>())) << body << " " << i;
      const Json& d = e.at("dual_quaternion");
      EXPECT_EQ(bits(dq.at(body)[i].pose.dual.z), bits(d.at("dual")[3].get<double>())) << body << " " << i;
    }
  }
  // What the flight recorder will write (each sample encoded from its struct) is what Cyclone put
  // on the wire: for every recorded twist and pose, encode(decode(bytes)) is the bytes.
  recording::SampleEncoder encoder;
  mcap::Bytes again;
  const auto same_when_reencoded = [&]<class Msg>(const std::string& topic, const dds_topic_descriptor_t& d) {
    for (const auto& bytes : r.by_topic.at(topic)) {
      const Msg m = recording::decode<Msg>(bytes);
      encoder.encode(d, &m, again);
      ASSERT_EQ(again, bytes) << topic;
    }
  };
  same_when_reencoded.operator()<dualpose_msg_Twist>("dualpose/twist", dualpose_msg_Twist_desc);
  same_when_reencoded.operator()<dualpose_msg_DualQuaternionPose>("dualpose/pose/dual_quaternion",
                                                                  dualpose_msg_DualQuaternionPose_desc);
  same_when_reencoded.operator()<dualpose_msg_DualTensorPose>("dualpose/pose/dual_tensor",
                                                              dualpose_msg_DualTensorPose_desc);
  same_when_reencoded.operator()<dualpose_msg_PositionQuaternionPose>("dualpose/pose/position_quaternion",
                                                                      dualpose_msg_PositionQuaternionPose_desc);
  same_when_reencoded.operator()<dualpose_msg_RodriguesPose>("dualpose/pose/rodrigues",
                                                             dualpose_msg_RodriguesPose_desc);
  same_when_reencoded.operator()<dualpose_msg_ScrewPose>("dualpose/pose/screw", dualpose_msg_ScrewPose_desc);

  // One frames message per pose update of the frames' source topic.
  EXPECT_EQ(r.by_topic.at("/dualpose/frames").size(), r.by_topic.at("dualpose/pose/position_quaternion").size());

  // integrate --input FILE.mcap == integrate < the JSON lines sent, line for line.
  ASSERT_EQ(run_cli({"integrate", "--input", file, "--to", "screw,rodrigues"}, "from_mcap"), 0)
      << read_text(scratch_.path("from_mcap.err"));
  ASSERT_EQ(run_cli({"integrate", "--to", "screw,rodrigues"}, "from_jsonl", input), 0);
  EXPECT_EQ(read_text(scratch_.path("from_mcap.out")), read_text(scratch_.path("from_jsonl.out")));
  EXPECT_FALSE(read_text(scratch_.path("from_jsonl.out")).empty());

  // mcap info names every channel, its count, and the compression.
  ASSERT_EQ(run_cli({"mcap", "info", file}, "info"), 0) << read_text(scratch_.path("info.err"));
  const std::string info = read_text(scratch_.path("info.out"));
  EXPECT_NE(info.find("messages:    " + std::to_string(r.messages)), std::string::npos) << info;
  EXPECT_NE(info.find("zstd: ["), std::string::npos) << info;
  EXPECT_NE(info.find("dualpose/twist"), std::string::npos) << info;
  EXPECT_NE(info.find(std::to_string(sent.size()) + " msgs"), std::string::npos) << info;
}

// The round trip: a recording played into a fresh dualposed and recorded again. The second
// recording's poses, every topic, every body, are the first's to the last byte.
TEST_F(Mcap, PlayingARecordingIntoAFreshServiceGivesTheSamePosesBitForBit) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 150, "space"));
  const std::string first = record_live_run(input, 450, {{}})[0];

  ChildProcess service = start_service({}, "dualposed2");
  const std::string second = scratch_.path("second.mcap");
  ChildProcess recorder = start_record(second, {}, "record_second");
  ChildProcess echo = start_echo("position_quaternion", 450, "echo2");
  ChildProcess play = start_cli({"play", first, "--domain", domain(), "--wait-readers", "2", "--rate", "4"}, "play");
  ASSERT_EQ(wait_exit(play, 60s, "dualpose play"), 0) << read_text(scratch_.path("play.err"));
  wait_for_poses(echo, "echo2");
  EXPECT_EQ(recorder.stop(20s), 0) << read_text(scratch_.path("record_second.err"));
  EXPECT_EQ(service.stop(10s), 0);

  const Recorded a = read_recording(first);
  const Recorded b = read_recording(second);
  EXPECT_EQ(a.by_topic.at("dualpose/twist"), b.by_topic.at("dualpose/twist"));  // played as recorded
  for (const char* topic : {"dualpose/pose/dual_quaternion", "dualpose/pose/dual_tensor",
                            "dualpose/pose/position_quaternion", "dualpose/pose/rodrigues", "dualpose/pose/screw"}) {
    SCOPED_TRACE(topic);
    // Per instance (body; and order, for rodrigues): the order between instances is the network's.
    const auto by_instance = [&](const Recorded& r) {
      std::map<std::string, std::vector<std::vector<std::uint8_t>>> out;
      for (const auto& bytes : r.by_topic.at(topic)) {
        // Every pose type starts with its body; RodriguesPose's second key, order, follows it.
        recording::CdrReader cdr(bytes);
        char body[dds::kKeyBytes];
        cdr.bounded_string(body);
        std::string key = body;
        if (std::string(topic).ends_with("rodrigues")) key.append(1, '/').append(std::to_string(cdr.u8()));
        out[key].push_back(bytes);
      }
      return out;
    };
    const auto pa = by_instance(a), pb = by_instance(b);
    EXPECT_EQ(pa.size(), std::string(topic).ends_with("rodrigues") ? 2 * kBodies.size() : kBodies.size());
    EXPECT_EQ(pa, pb);
  }
}

// kill -9 of the recorder: the file is refused (no footer) with a pointer to --recover, and
// --recover writes every chunk it holds to a complete file: a gapless prefix of each body's twists.
TEST_F(Mcap, ARecorderKilledOutrightIsRecovered) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 400, "body"));
  ChildProcess service = start_service();
  const std::string broken = scratch_.path("broken.mcap");
  ChildProcess recorder = start_record(broken, {"--chunk-size", "4KiB", "--chunk-interval", "0.1"}, "record");
  ChildProcess echo = start_echo("position_quaternion", 1200, "echo");
  ChildProcess send = start_cli({"send", "--wait-readers", "2", "--rate", "2000", "--quiet"}, "send", input);
  ASSERT_EQ(wait_exit(send, 60s, "dualpose send"), 0);
  wait_for_poses(echo, "echo");
  recorder.signal(SIGKILL);
  EXPECT_EQ(recorder.wait_for(10s).value_or(0), 128 + SIGKILL);
  EXPECT_EQ(service.stop(10s), 0);

  EXPECT_NE(run_cli({"mcap", "info", broken}, "info"), 0);
  const std::string refusal = read_text(scratch_.path("info.err"));
  EXPECT_NE(refusal.find("--recover"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("offset"), std::string::npos) << refusal;
  EXPECT_NE(run_cli({"play", broken, "--domain", domain()}, "play_broken"), 0);

  const std::string fixed = scratch_.path("fixed.mcap");
  ASSERT_EQ(run_cli({"record", "--recover", broken, fixed}, "recover"), 0) << read_text(scratch_.path("recover.err"));
  const Recorded r = read_recording(fixed);
  const auto& twists = r.by_topic.at("dualpose/twist");
  // Everything arrived long before the kill, and every chunk was closed within 0.1 s: all of it.
  EXPECT_EQ(twists.size(), 1200u) << read_text(scratch_.path("recover.err"));
  for (const auto& [body, seqs] : twist_seqs(r)) expect_gapless(seqs, 1, body);
}

// --max-bytes: the run is split into numbered files, each complete and within the size, that
// together hold every twist once; SIGTERM finishes the last one as SIGINT does.
TEST_F(Mcap, RotationSplitsARunIntoCompleteFiles) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 300, "body"));
  const std::string base = record_live_run(input, 900, {{"--max-bytes", "64KiB", "--chunk-size", "8KiB"}}, SIGTERM)[0];
  std::uint64_t twists = 0;
  int files = 0;
  for (int n = 1;; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "live0_%04d.mcap", n);
    const std::string path = scratch_.path(name);
    if (!std::filesystem::exists(path)) break;
    ++files;
    EXPECT_LE(std::filesystem::file_size(path), 64u * 1024u) << path;
    const Recorded r = read_recording(path);
    if (r.by_topic.count("dualpose/twist") != 0) twists += r.by_topic.at("dualpose/twist").size();
  }
  EXPECT_GE(files, 3);
  EXPECT_FALSE(std::filesystem::exists(base));  // rotation numbers every file
  EXPECT_EQ(twists, 900u);
}

// --start and --duration play exactly the messages of that stretch of the recording; --loop plays
// it again and again until SIGINT.
TEST_F(Mcap, PlayHonoursStartDurationAndLoop) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream(kBodies, 200, "body"));
  const std::string file = record_live_run(input, 600, {{}})[0];
  std::vector<mcap::Timestamp> times;
  {
    mcap::Reader reader(file);
    reader.read_messages({}, [&](const mcap::MessageView& m) {
      if (m.channel.topic == "dualpose/twist") times.push_back(m.header.log_time);
      return true;
    });
  }
  ASSERT_EQ(times.size(), 600u);
  mcap::Reader reader(file);
  const mcap::Timestamp first = reader.statistics()->message_start_time;
  const double start_s = static_cast<double>(times[150] - first) * 1e-9;
  const double duration_s = static_cast<double>(times[450] - times[150]) * 1e-9;
  const auto expected = std::count_if(times.begin(), times.end(), [&](mcap::Timestamp t) {
    return t >= first + static_cast<mcap::Timestamp>(start_s * 1e9) &&
           t < first + static_cast<mcap::Timestamp>(start_s * 1e9) + static_cast<mcap::Timestamp>(duration_s * 1e9);
  });
  char start[32], duration[32];
  std::snprintf(start, sizeof start, "%.9f", start_s);
  std::snprintf(duration, sizeof duration, "%.9f", duration_s);

  const std::string part = scratch_.path("part.mcap");
  ChildProcess recorder = start_record(part, {"--topics", "twist"}, "record_part");
  ChildProcess play = start_cli({"play", file, "--domain", domain(), "--wait-readers", "1", "--start", start,
                                 "--duration", duration, "--topics", "twist"},
                                "play_part");
  ASSERT_EQ(wait_exit(play, 60s, "dualpose play"), 0) << read_text(scratch_.path("play_part.err"));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(recorder.stop(20s), 0);
  EXPECT_EQ(read_recording(part).by_topic.at("dualpose/twist").size(), static_cast<std::size_t>(expected));

  const std::string looped = scratch_.path("looped.mcap");
  ChildProcess again = start_record(looped, {"--topics", "twist"}, "record_loop");
  ChildProcess loop = start_cli(
      {"play", file, "--domain", domain(), "--wait-readers", "1", "--rate", "0", "--loop", "--topics", "twist"},
      "play_loop");
  EXPECT_TRUE(wait_for_text(scratch_.path("play_loop.err"), "-> DDS", 20s));
  std::this_thread::sleep_for(2s);
  EXPECT_EQ(loop.stop(20s), 0) << read_text(scratch_.path("play_loop.err"));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(again.stop(20s), 0);
  EXPECT_GT(read_recording(looped).by_topic.at("dualpose/twist").size(), 2 * times.size());
}

// A cdr channel without a schema cannot be put on DDS: play says which, and why.
TEST_F(Mcap, PlayRefusesAChannelWithoutASchema) {
  const std::string file = scratch_.path("schemaless.mcap");
  {
    mcap::Writer w(std::make_unique<mcap::FileSink>(file), {});
    w.add_channel({1, 0, "dualpose/twist", "cdr", {}});
    w.write({1, 0, 1, 1}, mcap::Bytes{0, 1, 0, 0});
    w.close();
  }
  EXPECT_NE(run_cli({"play", file, "--domain", domain(), "--topics", "dualpose/twist"}, "play"), 0);
  const std::string err = read_text(scratch_.path("play.err"));
  EXPECT_NE(err.find("channel 1 (\"dualpose/twist\") has no schema"), std::string::npos) << err;
}

// Bad input files: play and integrate refuse them with the offset of what is wrong.
TEST_F(Mcap, PlayAndIntegrateRefuseACorruptFileNamingTheOffset) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"only"}, 100, "body"));
  const std::string file = record_live_run(input, 100, {{"--compression", "none", "--chunk-size", "2KiB"}})[0];
  mcap::Reader reader(file);
  // A chunk after the first that holds twists (a chunk of poses only, play and integrate skip).
  std::uint16_t twist_channel = 0;
  for (const auto& [id, c] : reader.channels())
    if (c.topic == "dualpose/twist") twist_channel = id;
  std::vector<mcap::ChunkIndex> with_twists;
  for (const mcap::ChunkIndex& c : reader.chunk_indexes())
    if (c.message_index_offsets.count(twist_channel) != 0) with_twists.push_back(c);
  ASSERT_GE(with_twists.size(), 2u);
  const mcap::ChunkIndex chunk = with_twists[1];
  std::string bytes = read_text(file);
  bytes[chunk.chunk_start_offset + chunk.chunk_length - 5] ^= 0x40;  // inside its records: the CRC fails
  const std::string bad = scratch_.path("bad.mcap");
  write_text(bad, bytes);
  EXPECT_NE(run_cli({"integrate", "--input", bad}, "integrate_bad"), 0);
  const std::string err = read_text(scratch_.path("integrate_bad.err"));
  EXPECT_NE(err.find("offset " + std::to_string(chunk.chunk_start_offset) + ": Chunk: CRC mismatch"), std::string::npos)
      << err;
  EXPECT_NE(run_cli({"play", bad, "--domain", domain(), "--rate", "0"}, "play_bad"), 0);
  EXPECT_NE(read_text(scratch_.path("play_bad.err")).find("CRC mismatch"), std::string::npos);
}

}  // namespace
}  // namespace dualpose::it
