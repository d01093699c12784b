// `dualpose integrate` run as a process (docs/protocol.md §CLI and §Integration): the binary is run on JSON-lines
// input files and its stdout, stderr and exit status are checked.
//
//   * every case of tests/data/vectors/screw_motion.jsonl, fed as 1 kHz samples of its constant twist,
//     ends on `final` within 1e-9, for each method;
//   * bodies interleaved in one stream give, line for line, what each body gives alone;
//   * bad lines (bad JSON, bad fields, samples the integrator rejects) each give {"error":..} and
//     the tool goes on unchanged, exiting non-zero.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "json_compare.hpp"

namespace dualpose::test {
namespace {

struct Result {
  int status = -1;
  std::vector<std::string> lines;  ///< stdout, one entry a line
  std::string err;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `dualpose integrate <args>` with `input` on stdin.
Result integrate(const std::vector<std::string>& input, const std::string& args = "") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  std::string stem = "dualpose_integrate_test_" + std::to_string(::getpid()) + "_" +
                     ::testing::UnitTest::GetInstance()->current_test_info()->name();
  for (char& ch : stem)
    if (ch == '/') ch = '_';
  const std::filesystem::path in = dir / (stem + ".in"), out = dir / (stem + ".out"), err = dir / (stem + ".err");
  {
    std::ofstream f(in);
    for (const std::string& line : input) f << line << '\n';
  }
  const std::string cmd = std::string("'") + DUALPOSE_CLI + "' integrate " + args + " < '" + in.string() + "' > '" +
                          out.string() + "' 2> '" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::istringstream lines(slurp(out));
  for (std::string line; std::getline(lines, line);) r.lines.push_back(line);
  r.err = slurp(err);
  std::filesystem::remove(in);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

std::string sample_line(const std::string& body, std::int64_t stamp_ns, std::uint64_t seq, const std::string& frame,
                        const Json& twist) {
  return Json{{"body", body}, {"stamp_ns", stamp_ns}, {"seq", seq}, {"frame", frame}, {"twist", twist}}.dump();
}

Json scaled_twist(const Json& twist, double c) {
  Json out = twist;
  for (const char* part : {"primal", "dual"})
    for (auto& x : out[part]) x = c * x.get<double>();
  return out;
}

/// A case's constant twist as 1 kHz samples from 0 to its duration, which (stamps being integer
/// ns) is rounded to the nanosecond; the twist is scaled by duration / rounded duration so that
/// the exact final pose exp(duration twist) is unchanged by the rounding.
std::vector<std::string> constant_twist_samples(const std::string& body, const Json& c) {
  const double duration = c["duration"].get<double>();
  const auto end_ns = static_cast<std::int64_t>(std::llround(duration * 1e9));
  const Json twist = scaled_twist(c["twist"], duration / (static_cast<double>(end_ns) * 1e-9));
  const std::string frame = c["frame"].get<std::string>();
  std::vector<std::string> lines;
  std::uint64_t seq = 0;
  for (std::int64_t t = 0; t < end_ns; t += 1'000'000) lines.push_back(sample_line(body, t, ++seq, frame, twist));
  lines.push_back(sample_line(body, end_ns, ++seq, frame, twist));
  return lines;
}

class ScrewMotion : public ::testing::TestWithParam<const char*> {};

TEST_P(ScrewMotion, ReproducesEveryCaseWithin1e9) {
  const std::vector<Json> cases = read_json_lines(vectors_file("screw_motion.jsonl"));
  ASSERT_EQ(cases.size(), 40u);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("screw_motion.jsonl case " + std::to_string(i) + " (" + cases[i]["frame"].get<std::string>() + ")");
    const std::vector<std::string> input = constant_twist_samples("case", cases[i]);
    const Result r = integrate(
        input, std::string("--method ") + GetParam() + " --to matrix --initial '" + cases[i]["initial"].dump() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_EQ(r.lines.size(), input.size());
    const Json last = Json::parse(r.lines.back());
    const Json& expected = cases[i]["final"]["matrix"];
    ASSERT_EQ(last["matrix"].size(), 16u);
    double worst = 0.0;
    for (int k = 0; k < 16; ++k)
      worst = std::max(worst, std::abs(last["matrix"][k].get<double>() - expected[k].get<double>()));
    EXPECT_LE(worst, 1e-9);
    EXPECT_EQ(last["body"], "case");
    EXPECT_EQ(last["seq"], input.size());
    EXPECT_EQ(last["stamp_ns"], std::llround(cases[i]["duration"].get<double>() * 1e9));
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, ScrewMotion,
                         ::testing::Values("cayley-rk4", "cayley-exact", "rodrigues-rk4", "cayley-magnus4"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                           std::string name = param.param;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

/// Three bodies (both frames) with different time-varying twists and sample times.
std::map<std::string, std::vector<std::string>> three_bodies() {
  std::map<std::string, std::vector<std::string>> bodies;
  for (int b = 0; b < 3; ++b) {
    const std::string name = "body" + std::to_string(b);
    for (int k = 0; k < 200; ++k) {
      const double t = 1e-3 * k;
      const Json twist{{"primal", {std::sin(t + b), 0.5 * b - 0.3, std::cos(3 * t)}},
                       {"dual", {0.2 * b, std::sin(2 * t), -0.4}}};
      bodies[name].push_back(sample_line(name, 1'000'000LL * k + 1000 * b, k + 1, b == 1 ? "body" : "space", twist));
    }
  }
  return bodies;
}

TEST(Integrate, InterleavedBodiesGiveWhatEachGivesAlone) {
  const auto bodies = three_bodies();
  const std::string args = "--method cayley-rk4 --hold cubic --to dual_quaternion,screw,rodrigues --order 3";
  std::vector<std::string> interleaved;
  for (std::size_t k = 0; k < 200; ++k)
    for (const auto& [name, lines] : bodies) interleaved.push_back(lines[k]);
  const Result mixed = integrate(interleaved, args);
  ASSERT_EQ(mixed.status, 0) << mixed.err;
  ASSERT_EQ(mixed.lines.size(), interleaved.size());

  std::map<std::string, std::vector<std::string>> mixed_by_body;
  for (const std::string& line : mixed.lines) mixed_by_body[Json::parse(line)["body"]].push_back(line);
  for (const auto& [name, lines] : bodies) {
    const Result alone = integrate(lines, args);
    ASSERT_EQ(alone.status, 0) << alone.err;
    EXPECT_EQ(mixed_by_body[name], alone.lines) << name;
  }
  const Json first = Json::parse(mixed.lines.front());
  for (const char* key : {"body", "stamp_ns", "seq", "dual_quaternion", "screw", "rodrigues"})
    EXPECT_TRUE(first.contains(key)) << key;
  EXPECT_EQ(first["rodrigues"]["order"], 3);
  EXPECT_EQ(first["dual_quaternion"], (Json{{"real", {1.0, 0.0, 0.0, 0.0}}, {"dual", {0.0, 0.0, 0.0, 0.0}}}));
}

// The default method is cayley-magnus4 (docs/protocol.md §Integration): no --method gives its poses,
// line for line, not cayley-rk4's, and --help names it as the default.
TEST(Integrate, DefaultMethodIsCayleyMagnus4) {
  const auto bodies = three_bodies();
  const std::vector<std::string>& lines = bodies.at("body1");
  const Result plain = integrate(lines, "--to dual_quaternion");
  const Result magnus = integrate(lines, "--method cayley-magnus4 --to dual_quaternion");
  const Result rk4 = integrate(lines, "--method cayley-rk4 --to dual_quaternion");
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(plain.lines.size(), lines.size());
  EXPECT_EQ(plain.lines, magnus.lines);
  EXPECT_NE(plain.lines, rk4.lines);
  const Result help = integrate({}, "--help");
  ASSERT_EQ(help.status, 0) << help.err;
  bool named = false;
  for (const std::string& line : help.lines)
    named = named || (line.find("--method") != std::string::npos && line.find("}=cayley-magnus4") != std::string::npos);
  EXPECT_TRUE(named) << "--help does not show cayley-magnus4 as the default of --method";
}

TEST(Integrate, BadLinesGiveErrorsAndTheToolGoesOn) {
  const auto bodies = three_bodies();
  const std::vector<std::string>& good = bodies.at("body0");
  const Json twist{{"primal", {0.1, 0.2, 0.3}}, {"dual", {0.0, 0.0, 1.0}}};
  // Each bad line, inserted after good line 10, with the text its error must contain.
  const std::vector<std::pair<std::string, std::string>> bad{
      {"not json", "invalid JSON"},
      {"[1,2,3]", "expected a JSON object"},
      {R"({"body":"body0","stamp_ns":1,"seq":99})", "frame"},
      {sample_line("body0", 5'000'000, 3, "space", twist), "body0: stamp_not_after_last"},  // duplicate-ish, old stamp
      {sample_line("body0", 10'000'000, 100, "space", twist), "body0: stamp_not_after_last"},  // equal stamp
      {sample_line("body0", 10'500'000, 5, "space", twist), "body0: seq_not_increasing"},
      {sample_line("body0", 10'500'000, 100, "body", twist), "body0: frame_changed"},
      {sample_line("body0", 10'500'000, 100, "space", Json{{"primal", {1e5, 0, 0}}, {"dual", {0, 0, 0}}}),
       "body0: angular_rate_too_large"},
      {sample_line("body0", 10'500'000, 100, "sideways", twist), "frame"},
  };
  std::vector<std::string> input(good.begin(), good.begin() + 11);
  for (const auto& [line, why] : bad) input.push_back(line);
  input.insert(input.end(), good.begin() + 11, good.end());

  const Result clean = integrate(good);
  const Result r = integrate(input);
  ASSERT_EQ(clean.status, 0) << clean.err;
  EXPECT_NE(r.status, 0);
  ASSERT_EQ(r.lines.size(), input.size());
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const Json out = Json::parse(r.lines[11 + i]);
    ASSERT_TRUE(out.contains("error")) << r.lines[11 + i];
    EXPECT_NE(out["error"].get<std::string>().find(bad[i].second), std::string::npos) << out["error"];
  }
  // A rejected sample changes nothing: every good line gives exactly what it gives without them.
  std::vector<std::string> good_out(r.lines.begin(), r.lines.begin() + 11);
  good_out.insert(good_out.end(), r.lines.begin() + 11 + static_cast<std::ptrdiff_t>(bad.size()), r.lines.end());
  EXPECT_EQ(good_out, clean.lines);
  EXPECT_NE(r.err.find("line 12"), std::string::npos) << r.err;
}

TEST(Integrate, BadOptionsFailBeforeReading) {
  for (const char* args : {"--method euler", "--hold zero", "--order 0", "--to quaternion",
                           "--initial '{\"matrix\":[1]}'", "--gap-policy skip", "--max-step -1", "--max-gap-ns 0"}) {
    const Result r = integrate({}, args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
}

TEST(Integrate, ABadIntegratorConfigurationNamesTheFlag) {
  // A step below the lower bound, and a gap limit that would take 1e8 substeps of the default
  // step: each message names the flag the user gave.
  const Result step = integrate({}, "--max-step 1e-9");
  EXPECT_NE(step.status, 0);
  EXPECT_NE(step.err.find("--max-step: must be finite and at least 1e-06 s, got 1e-09"), std::string::npos) << step.err;
  const Result gap = integrate({}, "--max-gap-ns 100000000000000");
  EXPECT_NE(gap.status, 0);
  EXPECT_NE(gap.err.find("--max-gap-ns: an interval of up to 100000 s"), std::string::npos) << gap.err;
  EXPECT_NE(gap.err.find("1e+08 substeps per sample, more than the 1e+06 allowed"), std::string::npos) << gap.err;
}

TEST(Integrate, GapPolicyAndMaxStepMapToTheIntegrator) {
  const Json twist{{"primal", {0.0, 0.0, 1.0}}, {"dual", {1.0, 0.0, 0.0}}};
  const std::vector<std::string> input{sample_line("g", 0, 1, "space", twist),
                                       sample_line("g", 2'000'000'000, 2, "space", twist)};
  // Reset: nothing integrated across the 2 s gap (limit 1 s): the pose stays the identity.
  const Result reset = integrate(input, "--to exponential --max-gap-ns 1000000000 --gap-policy reset");
  ASSERT_EQ(reset.status, 0) << reset.err;
  EXPECT_EQ(Json::parse(reset.lines[1])["exponential"], (Json{{"primal", {0.0, 0.0, 0.0}}, {"dual", {0.0, 0.0, 0.0}}}));
  // Hold: the last twist integrated over 2 s: exp(2 twist), log = 2 twist.
  const Result hold = integrate(
      input, "--method cayley-exact --to exponential --max-gap-ns 1000000000 --gap-policy hold --max-step 0.01");
  ASSERT_EQ(hold.status, 0) << hold.err;
  const Json log = Json::parse(hold.lines[1])["exponential"];
  EXPECT_NEAR(log["primal"][2].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(log["dual"][0].get<double>(), 2.0, 1e-12);
}

}  // namespace
}  // namespace dualpose::test
