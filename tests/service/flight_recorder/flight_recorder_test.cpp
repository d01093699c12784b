// The flight recorder without a network: a real Pipeline with the FlightRecorder as its tap and a
// sink, a real MCAP file; read back as `dualpose integrate --input` reads it, it integrates to the
// poses the pipeline published, bit for bit, rejections and set poses included.
#include "flight_recorder/flight_recorder.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dds/convert.hpp"
#include "integrate/offline_integration.hpp"
#include "json/json_fwd.hpp"
#include "mcap/reader.hpp"
#include "pipeline/pipeline.hpp"
#include "recording/cdr.hpp"
#include "recording/inputs.hpp"

#include <nlohmann/json.hpp>

using namespace dualpose;
using namespace dualpose::service;

namespace {

/// Every pose published, per body, in order.
struct KeepAll final : PoseSink {
  std::map<std::string, std::vector<DualQuaternion>> poses;
  PublishCount publish(const PoseUpdate& u) noexcept override {
    poses[std::string(u.body.view())].push_back(u.pose.dual_quaternion());
    return {1, 0};
  }
};

std::shared_ptr<spdlog::logger> null_log() {
  return std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>());
}

TwistSample sample(std::uint64_t seq, double k) {
  const double t = 1e-3 * static_cast<double>(seq);
  return TwistSample{1'000'000 * static_cast<std::int64_t>(seq), seq, Frame::Body,
                     DualVector{Eigen::Vector3d(k * std::sin(3 * t), 2.0 * std::cos(5 * t), 0.5 * k),
                                Eigen::Vector3d(0.3, -0.2 * t * k, 0.1 + std::sin(t))}};
}

std::vector<double> numbers(const DualQuaternion& q) {
  return {q.real.w(), q.real.x(), q.real.y(), q.real.z(), q.dual.w(), q.dual.x(), q.dual.y(), q.dual.z()};
}

struct FlightRecorderTest : ::testing::Test {
  std::string dir = ::testing::TempDir() + "/flight_recorder_test_" + std::to_string(::getpid());
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
};

TEST_F(FlightRecorderTest, TheRecordingIntegratesToThePublishedPosesBitForBit) {
  ServiceConfig config;
  config.record = dir + "/run.mcap";
  KeepAll published;
  std::optional<FlightRecorder> recorder(std::in_place, config, null_log());
  Pipeline pipeline(config.integrator, config.history, 16, {&published, &*recorder}, null_log(), 1'000'000'000);
  pipeline.set_tap(&*recorder);
  const std::vector<std::string> bodies{"arm", "tool", "probe"};
  const Pose set = Pose::from_rotation_position(Eigen::Quaterniond(-0.6, 0, 0.8, 0), Eigen::Vector3d(1, -2, 0.5));
  for (std::uint64_t seq = 1; seq <= 300; ++seq) {
    for (std::size_t b = 0; b < bodies.size(); ++b) pipeline.on_twist(bodies[b], sample(seq, 1.0 + 0.1 * b), 0);
    if (seq == 100) pipeline.on_twist("arm", sample(50, 1.0), 0);           // stale: rejected, recorded all the same
    if (seq == 150) (void)pipeline.on_set_pose("tool", 150'500'000, set);   // applied
    if (seq == 200) (void)pipeline.on_set_pose("probe", 180'000'000, set);  // inside the history: rewound
  }
  Counters counters;
  recorder->add_counters(counters);
  recorder->close();
  std::map<std::string, std::uint64_t> count;
  counters.for_each([&](std::string_view name, std::uint64_t v) { count[std::string(name)] = v; });
  EXPECT_EQ(count.at("recorder_dropped"), 0u);
  EXPECT_EQ(count.at("recorder_files"), 1u);
  // 901 twists, 2 set poses, 902 poses and their 902 frames.
  EXPECT_EQ(count.at("recorder_messages"), 901u + 2u + 2u * 902u);
  EXPECT_GT(count.at("recorder_bytes"), 0u);
  EXPECT_EQ(recorder->files(), std::vector<std::string>{config.record});

  // What `dualpose integrate --input` does, line by line.
  mcap::Reader reader(config.record);
  integrate::OfflineIntegration offline(integrate::Options{});
  std::map<std::string, std::vector<std::vector<double>>> integrated;
  int refused = 0;
  recording::for_each_input(reader, [&](const json::Json& line, const std::string&) {
    try {
      if (const std::optional<json::Json> out = offline.line(line)) {
        std::vector<double> v;
        for (const char* part : {"real", "dual"})
          for (const json::Json& x : out->at("dual_quaternion").at(part)) v.push_back(x.get<double>());
        integrated[out->at("body").get<std::string>()].push_back(v);
      }
      return true;
    } catch (const std::exception&) {
      ++refused;
      return false;
    }
  });
  EXPECT_EQ(refused, 1);  // the stale twist, as the pipeline refused it
  for (const std::string& body : bodies) {
    SCOPED_TRACE(body);
    const auto& want = published.poses.at(body);
    ASSERT_EQ(integrated.at(body).size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      const std::vector<double> w = numbers(want[i]);
      for (std::size_t k = 0; k < w.size(); ++k) {
        std::uint64_t a, b;
        std::memcpy(&a, &integrated.at(body)[i][k], 8);
        std::memcpy(&b, &w[k], 8);
        ASSERT_EQ(a, b) << i << " " << k << ": " << integrated.at(body)[i][k] << " != " << w[k];
      }
    }
  }

  // The poses in the file are those published, in order.
  std::map<std::string, std::size_t> next;
  std::size_t poses = 0;
  reader.read_messages({}, [&](const mcap::MessageView& m) {
    if (m.channel.topic != "dualpose/pose/dual_quaternion") return true;
    const auto msg = recording::decode<dualpose_msg_DualQuaternionPose>(m.data);
    const std::string body(dds::key_view(msg.body));
    EXPECT_EQ(numbers(dds::to_core(msg.pose)), numbers(published.poses.at(body).at(next[body]++))) << body;
    ++poses;
    return true;
  });
  EXPECT_EQ(poses, 902u);
}

TEST_F(FlightRecorderTest, AFileThatCannotBeCreatedNamesTheKeyAndThePath) {
  ServiceConfig config;
  config.record = dir + "/missing/run.mcap";
  config.sources.from_file("service.record", "d.toml:7:10");
  try {
    FlightRecorder recorder(config, null_log());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "d.toml:7:10: service.record: cannot create " + config.record +
                                         ": No such file or directory (the directory must exist and be writable)");
  }
}

}  // namespace
