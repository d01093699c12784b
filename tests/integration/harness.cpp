#include "harness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "dualpose/integrator.hpp"
#include "json/twist_json.hpp"

namespace dualpose::it {

namespace fs = std::filesystem;

Scratch::Scratch() {
  std::string tmpl = (fs::temp_directory_path() / "dualpose-it-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  dir_ = tmpl;
}
Scratch::~Scratch() {
  std::error_code ec;
  if (const char* keep = std::getenv("DUALPOSE_KEEP_SCRATCH"); keep && *keep == '1')
    std::fprintf(stderr, "scratch kept: %s\n", dir_.c_str());
  else
    fs::remove_all(dir_, ec);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::vector<Json> read_json_lines(const std::string& path) {
  std::vector<Json> out;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) out.push_back(Json::parse(line));
  return out;
}

void write_json_lines(const std::string& path, const std::vector<Json>& lines) {
  std::ofstream out(path);
  for (const Json& line : lines) out << line.dump() << '\n';
}

bool wait_for_text(const std::string& path, const std::string& text, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    if (read_text(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(10ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

namespace {
bool bitwise_equal(const Json& a, const Json& b, const std::string& where, std::string& diff) {
  if (a.is_number() && b.is_number()) {
    if (a.is_number_float() || b.is_number_float()) {
      const double x = a.get<double>(), y = b.get<double>();
      if (std::memcmp(&x, &y, sizeof x) == 0) return true;
    } else if (a == b) {
      return true;
    }
    diff = where + ": " + a.dump() + " != " + b.dump();
    return false;
  }
  if (a.type() != b.type()) {
    diff = where + ": " + a.dump() + " != " + b.dump();
    return false;
  }
  if (a.is_object()) {
    if (a.size() != b.size()) return diff = where + ": keys differ: " + a.dump() + " vs " + b.dump(), false;
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return diff = where + ": no key " + it.key() + " in " + b.dump(), false;
      if (!bitwise_equal(it.value(), b.at(it.key()), where + "." + it.key(), diff)) return false;
    }
    return true;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return diff = where + ": lengths differ", false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!bitwise_equal(a[i], b[i], where + "[" + std::to_string(i) + "]", diff)) return false;
    return true;
  }
  if (a == b) return true;
  diff = where + ": " + a.dump() + " != " + b.dump();
  return false;
}
}  // namespace

void expect_bitwise_equal(const Json& a, const Json& b, const std::string& where) {
  std::string diff;
  EXPECT_TRUE(bitwise_equal(a, b, where, diff)) << diff;
}

std::vector<std::string> all_test_names() {
  std::vector<std::string> names;
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  for (int s = 0; s < unit.total_test_suite_count(); ++s) {
    const ::testing::TestSuite& suite = *unit.GetTestSuite(s);
    for (int t = 0; t < suite.total_test_count(); ++t)
      names.push_back(std::string(suite.name()) + "." + suite.GetTestInfo(t)->name());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::uint32_t domain_for(const std::string& full_name) {
  // Every ctest job runs this same binary, which registers the same tests: the rank of a name
  // among them is the same in every job and distinct per test.
  const std::vector<std::string> names = all_test_names();
  const auto it = std::lower_bound(names.begin(), names.end(), full_name);
  if (it == names.end() || *it != full_name) throw std::logic_error("unknown test " + full_name);
  return kFirstDomain + static_cast<std::uint32_t>(it - names.begin());
}

void ProcessTest::SetUp() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  domain_ = domain_for(std::string(info->test_suite_name()) + "." + info->name());
  if (const char* in = std::getenv("DUALPOSE_IN_NETNS"); !in || std::string(in) != "1")
    GTEST_SKIP() << "integration tests talk DDS: run them inside `bash tools/netns.sh ctest ...`";
  const fs::path config = fs::path(DUALPOSE_SOURCE_DIR) / "deploy/cyclonedds-loopback.xml";
  if (fs::exists(config)) {
    child_env_.env.emplace_back("CYCLONEDDS_URI", "file://" + config.string());
    ::setenv("CYCLONEDDS_URI", ("file://" + config.string()).c_str(), 1);  // this process's own participants
  }
}

ChildProcess ProcessTest::start_service(const std::vector<std::string>& args, const std::string& name) {
  std::vector<std::string> argv = launcher_;
  const char* other = std::getenv("DUALPOSE_TEST_DUALPOSED");
  argv.insert(argv.end(),
              {other != nullptr && *other != '\0' ? other : DUALPOSED_PATH, "--domain", std::to_string(domain_)});
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess::Options o = child_env_;
  o.stdin_path = "/dev/null";
  o.stdout_path = scratch_.path(name + ".out");
  o.stderr_path = scratch_.path(name + ".log");
  return ChildProcess(argv, o);
}

ChildProcess ProcessTest::start_cli(const std::vector<std::string>& args, const std::string& name,
                                    const std::string& in) {
  std::vector<std::string> argv = launcher_;
  argv.emplace_back(DUALPOSE_CLI_PATH);
  argv.insert(argv.end(), args.begin(), args.end());
  static const std::set<std::string> on_dds{"send", "echo", "demo", "set-pose", "status"};  // the networked ones
  if (!args.empty() && on_dds.count(args[0]) != 0) {
    argv.emplace_back("--domain");
    argv.push_back(std::to_string(domain_));
  }
  ChildProcess::Options o = child_env_;
  o.stdin_path = in.empty() ? "/dev/null" : in;
  o.stdout_path = scratch_.path(name + ".out");
  o.stderr_path = scratch_.path(name + ".err");
  return ChildProcess(argv, o);
}

ChildProcess ProcessTest::start_echo(const std::string& topic, std::uint64_t count, const std::string& name,
                                     const std::vector<std::string>& extra) {
  std::vector<std::string> args{"echo", "--topic", topic, "--count", std::to_string(count), "--timeout", "60"};
  args.insert(args.end(), extra.begin(), extra.end());
  ChildProcess echo = start_cli(args, name);
  EXPECT_TRUE(wait_for_text(scratch_.path(name + ".err"), "matched", 20s)) << name << " never matched a writer";
  std::this_thread::sleep_for(300ms);  // the writer's side of the match (discovery is symmetric but not simultaneous)
  return echo;
}

std::vector<Json> ProcessTest::integrate_offline(const std::string& input, const std::vector<std::string>& args) {
  std::vector<std::string> full{"integrate"};
  full.insert(full.end(), args.begin(), args.end());
  ChildProcess p = start_cli(full, "integrate", input);
  EXPECT_EQ(wait_exit(p, 60s, "dualpose integrate"), 0) << read_text(scratch_.path("integrate.err"));
  return read_json_lines(scratch_.path("integrate.out"));
}

void ProcessTest::send_file(const std::string& input, double rate_hz, const std::string& name) {
  ChildProcess send =
      start_cli({"send", "--wait-readers", "1", "--rate", std::to_string(rate_hz), "--quiet"}, name, input);
  EXPECT_EQ(wait_exit(send, 60s, "dualpose send"), 0) << read_text(scratch_.path(name + ".err"));
}

int ProcessTest::wait_exit(ChildProcess& child, std::chrono::milliseconds timeout, const std::string& what) {
  const std::optional<int> status = child.wait_for(timeout);
  EXPECT_TRUE(status.has_value()) << what << " did not exit within " << timeout.count() << " ms";
  return status.value_or(-1);
}

std::vector<Json> twist_stream(const std::vector<std::string>& bodies, int count, const std::string& frame,
                               std::uint64_t first_seq) {
  std::vector<Json> out;
  for (int i = 0; i < count; ++i) {
    const std::uint64_t seq = first_seq + static_cast<std::uint64_t>(i);
    const double t = 1e-3 * static_cast<double>(seq);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const double k = 1.0 + 0.1 * static_cast<double>(b);
      TwistSample s;
      s.stamp_ns = 1'000'000'000 + 1'000'000 * static_cast<std::int64_t>(seq);
      s.seq = seq;
      s.frame = frame == "body" ? Frame::Body : Frame::Space;
      s.twist = DualVector{Eigen::Vector3d(k * std::sin(3 * t), 2.0 * std::cos(5 * t), 0.5 * k),
                           Eigen::Vector3d(0.3, -0.2 * t * k, 0.1 + std::sin(t))};
      out.push_back(json::twist_sample_to_json(bodies[b], s));
    }
  }
  return out;
}

}  // namespace dualpose::it
