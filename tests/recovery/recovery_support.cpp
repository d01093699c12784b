#include "recovery_support.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "dds/convert.hpp"
#include "json/twist_json.hpp"
#include "state/checkpoint.hpp"

namespace dualpose::it {

namespace {
dds::Qos recorder_qos() {
  dds::Qos q;
  // Keep-last deep enough that the listener's takes lose nothing; volatile: only what is sent
  // while the test runs (it starts before the sender).
  q.reliable().keep_last(100000).durability(dds::Durability::Volatile);
  return q;
}
bool is_identity(const dualpose_msg_DualQuaternion& q) {
  return std::abs(q.real.w) == 1.0 && q.real.x == 0.0 && q.real.y == 0.0 && q.real.z == 0.0 && q.dual.w == 0.0 &&
         q.dual.x == 0.0 && q.dual.y == 0.0 && q.dual.z == 0.0;
}
}  // namespace

TwistRecorder::TwistRecorder(const dds::Participant& participant)
    : reader_(participant, dds::TopicNames{}.twist(), recorder_qos(), [this](const dualpose_msg_Twist& m) {
        std::lock_guard lock(mutex_);
        samples_.push_back(m);
      }) {
  samples_.reserve(1'100'000);
}

std::size_t TwistRecorder::count() {
  std::lock_guard lock(mutex_);
  return samples_.size();
}

std::size_t TwistRecorder::write(const std::string& path) {
  std::lock_guard lock(mutex_);
  std::ofstream out(path);
  for (const dualpose_msg_Twist& m : samples_) {
    TwistSample s;
    if (!dds::to_core(m, s)) throw std::runtime_error("recorded an undecodable twist");
    out << json::twist_sample_to_json(dds::key_view(m.body), s).dump() << '\n';
  }
  return samples_.size();
}

PoseWatcher::PoseWatcher(const dds::Participant& participant, bool keep_every_pose)
    : keep_every_pose_(keep_every_pose),
      subscriber_(participant, wire::PoseKind::DualQuaternion, {}, [this](const dds::PoseMessage& m) { on_pose(m); }) {}

void PoseWatcher::on_pose(const dds::PoseMessage& m) {
  const auto& pose = std::get<dualpose_msg_DualQuaternionPose>(m);
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  Body& b = bodies_[std::string(dds::key_view(pose.body))];
  if (b.poses > 0) {
    if (is_identity(pose.pose) && !is_identity(b.last.pose)) ++b.identity;
    if (pose.seq > b.last_seq) b.max_seq_gap = std::max(b.max_seq_gap, pose.seq - b.last_seq);
  } else if (is_identity(pose.pose) && pose.seq > 1) {
    ++b.identity;  // a first pose at the identity after the body's first sample: a lost state
  }
  ++b.poses;
  b.last_seq = std::max(b.last_seq, pose.seq);
  if (pose.seq >= b.last.seq) b.last = pose;
  b.last_arrival = now;
  arrivals_.push_back(now);
  if (keep_every_pose_) every_pose_.push_back(pose);
  ++total_;
}

std::vector<dualpose_msg_DualQuaternionPose> PoseWatcher::every_pose() {
  std::lock_guard lock(mutex_);
  return every_pose_;
}

std::map<std::string, PoseWatcher::Body> PoseWatcher::bodies() {
  std::lock_guard lock(mutex_);
  return bodies_;
}

std::uint64_t PoseWatcher::total() {
  std::lock_guard lock(mutex_);
  return total_;
}

std::optional<std::chrono::steady_clock::time_point> PoseWatcher::first_after(std::chrono::steady_clock::time_point t) {
  std::lock_guard lock(mutex_);
  const auto it = std::upper_bound(arrivals_.begin(), arrivals_.end(), t);
  if (it == arrivals_.end()) return std::nullopt;
  return *it;
}

void PoseWatcher::wait_quiet(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::uint64_t seen = total();
  auto since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const std::uint64_t now_seen = total();
    if (now_seen != seen) {
      seen = now_seen;
      since = std::chrono::steady_clock::now();
    } else if (std::chrono::steady_clock::now() - since >= quiet) {
      return;
    }
  }
}

std::map<std::string, Json> last_pose_per_body(const std::string& integrate_output) {
  std::map<std::string, Json> last;
  std::ifstream in(integrate_output);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    Json j = Json::parse(line);
    if (j.contains("error")) throw std::runtime_error("dualpose integrate: " + line);
    std::string body = j.at("body").get<std::string>();  // before j is moved from
    last[std::move(body)] = std::move(j);
  }
  return last;
}

namespace {
void expect_pose_near(const double (&have)[8], const Json& line, double tolerance, const std::string& body) {
  const Json& dq = line.at("dual_quaternion");
  const double want[8] = {dq["real"][0], dq["real"][1], dq["real"][2], dq["real"][3],
                          dq["dual"][0], dq["dual"][1], dq["dual"][2], dq["dual"][3]};
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(have[i], want[i], tolerance) << body << " component " << i;
}
}  // namespace

void expect_pose_near(const dualpose_msg_DualQuaternion& pose, const Json& line, double tolerance,
                      const std::string& what) {
  const double have[8] = {pose.real.w, pose.real.x, pose.real.y, pose.real.z,
                          pose.dual.w, pose.dual.x, pose.dual.y, pose.dual.z};
  expect_pose_near(have, line, tolerance, what);
}

void expect_checkpointed_poses(const std::string& path, const std::map<std::string, Json>& expected, double tolerance) {
  const auto states = service::read_checkpoint(path);
  ASSERT_TRUE(states.has_value()) << path;
  ASSERT_EQ(states->size(), expected.size());
  for (const service::NamedState& s : *states) {
    ASSERT_TRUE(expected.count(s.body)) << s.body;
    const Json& line = expected.at(s.body);
    EXPECT_EQ(s.state.core.seq, line.at("seq").get<std::uint64_t>()) << s.body;
    const DualQuaternion q = s.state.core.pose.dual_quaternion();  // the published form (sign convention)
    const double have[8] = {q.real.w(), q.real.x(), q.real.y(), q.real.z(),
                            q.dual.w(), q.dual.x(), q.dual.y(), q.dual.z()};
    expect_pose_near(have, line, tolerance, s.body);
  }
}

void expect_every_pose(const std::vector<dualpose_msg_DualQuaternionPose>& poses, const std::string& integrate_output,
                       double tolerance) {
  std::map<std::pair<std::string, std::uint64_t>, Json> by_seq;
  std::ifstream in(integrate_output);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    Json j = Json::parse(line);
    auto key = std::make_pair(j.at("body").get<std::string>(), j.at("seq").get<std::uint64_t>());
    by_seq.insert_or_assign(std::move(key), std::move(j));
  }
  std::size_t unknown = 0, differing = 0;
  for (const dualpose_msg_DualQuaternionPose& p : poses) {
    const auto it = by_seq.find({std::string(dds::key_view(p.body)), p.seq});
    if (it == by_seq.end()) {
      if (unknown++ < 5) ADD_FAILURE() << dds::key_view(p.body) << " seq " << p.seq << ": no such pose from integrate";
      continue;
    }
    const Json& dq = it->second.at("dual_quaternion");
    const double want[8] = {dq["real"][0], dq["real"][1], dq["real"][2], dq["real"][3],
                            dq["dual"][0], dq["dual"][1], dq["dual"][2], dq["dual"][3]};
    const double have[8] = {p.pose.real.w, p.pose.real.x, p.pose.real.y, p.pose.real.z,
                            p.pose.dual.w, p.pose.dual.x, p.pose.dual.y, p.pose.dual.z};
    for (int i = 0; i < 8; ++i) {
      if (std::abs(have[i] - want[i]) <= tolerance) continue;
      if (differing++ < 5)
        ADD_FAILURE() << dds::key_view(p.body) << " seq " << p.seq << " component " << i << ": " << have[i]
                      << " != " << want[i];
      break;
    }
  }
  EXPECT_EQ(unknown, 0u) << "of " << poses.size() << " poses";
  EXPECT_EQ(differing, 0u) << "of " << poses.size() << " poses";
}

void expect_final_poses(const std::map<std::string, PoseWatcher::Body>& watched,
                        const std::map<std::string, Json>& expected, double tolerance) {
  ASSERT_EQ(watched.size(), expected.size());
  for (const auto& [body, line] : expected) {
    ASSERT_TRUE(watched.count(body)) << body;
    const PoseWatcher::Body& b = watched.at(body);
    EXPECT_EQ(b.last.seq, line.at("seq").get<std::uint64_t>()) << body;
    expect_pose_near(b.last.pose, line, tolerance, body);
  }
}

PosesByWriter::PosesByWriter(const dds::Participant& participant)
    : reader_(participant, dds::TopicNames{}.pose(wire::PoseKind::DualQuaternion), dds::pose_qos()),
      thread_([this] { run(); }) {}

PosesByWriter::~PosesByWriter() {
  stop_ = true;
  thread_.join();
}

std::vector<PosesByWriter::Pose> PosesByWriter::poses() {
  std::lock_guard lock(mutex_);
  return poses_;
}

void PosesByWriter::run() {
  constexpr std::size_t kBatch = 256;
  std::vector<dualpose_msg_DualQuaternionPose> samples(kBatch);
  std::vector<dds_sample_info_t> infos(kBatch);
  std::vector<void*> ptrs(kBatch);
  for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &samples[i];
  while (!stop_) {
    const dds_return_t n = dds_take(reader_.handle(), ptrs.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    for (dds_return_t i = 0; i < n; ++i) {
      const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
      if (info.valid_data) {
        const auto& msg = samples[static_cast<std::size_t>(i)];
        poses_.push_back(Pose{msg, info.publication_handle, now});
        auto& last = last_seq_[std::string(dds::key_view(msg.body))];
        last = std::max(last, msg.seq);
      } else if (info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED)
        ++disposed_;
    }
  }
}

bool PosesByWriter::wait_for_seq(std::size_t bodies, std::uint64_t seq, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      const auto reached = static_cast<std::size_t>(
          std::count_if(last_seq_.begin(), last_seq_.end(), [&](const auto& b) { return b.second >= seq; }));
      if (reached >= bodies) return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::uint64_t PosesByWriter::lowest_last_seq() {
  std::lock_guard lock(mutex_);
  if (last_seq_.empty()) return 0;
  return std::min_element(last_seq_.begin(), last_seq_.end(),
                          [](const auto& a, const auto& b) { return a.second < b.second; })
      ->second;
}

std::map<std::string, std::set<dds_instance_handle_t>> writers_by_body(const std::vector<PosesByWriter::Pose>& poses,
                                                                       std::chrono::steady_clock::time_point from,
                                                                       std::chrono::steady_clock::time_point to) {
  std::map<std::string, std::set<dds_instance_handle_t>> out;
  for (const auto& p : poses)
    if (p.arrival >= from && p.arrival < to) out[std::string(dds::key_view(p.msg.body))].insert(p.writer);
  return out;
}

std::string integrate_recorded(TwistRecorder& recorder, const Scratch& scratch, process::ChildProcess::Options options,
                               std::size_t& samples) {
  const std::string input = scratch.path("recorded.jsonl");
  samples = recorder.write(input);
  options.stdin_path = input;
  options.stdout_path = scratch.path("integrate.out");
  options.stderr_path = scratch.path("integrate.err");
  process::ChildProcess integrate({DUALPOSE_CLI_PATH, "integrate", "--to", "dual_quaternion"}, options);
  const std::optional<int> status = integrate.wait_for(std::chrono::seconds(300));
  EXPECT_EQ(status, std::optional<int>(0)) << read_text(scratch.path("integrate.err"));
  return scratch.path("integrate.out");
}

void expect_every_pose_and_the_last(const std::vector<PosesByWriter::Pose>& got, const std::string& integrate_output,
                                    double tolerance) {
  std::vector<dualpose_msg_DualQuaternionPose> every;
  every.reserve(got.size());
  std::map<std::string, std::uint64_t> last_seq;
  for (const auto& p : got) {
    every.push_back(p.msg);
    auto& s = last_seq[std::string(dds::key_view(p.msg.body))];
    s = std::max(s, p.msg.seq);
  }
  expect_every_pose(every, integrate_output, tolerance);
  std::size_t short_of_last = 0;
  for (const auto& [body, line] : last_pose_per_body(integrate_output))
    short_of_last += last_seq[body] != line.at("seq").get<std::uint64_t>();
  EXPECT_EQ(short_of_last, 0u) << "bodies whose last pose is not that of their last sample";
}

std::set<dds_instance_handle_t> all_writers(const std::map<std::string, std::set<dds_instance_handle_t>>& by_body) {
  std::set<dds_instance_handle_t> out;
  for (const auto& [body, writers] : by_body) out.insert(writers.begin(), writers.end());
  return out;
}

}  // namespace dualpose::it
