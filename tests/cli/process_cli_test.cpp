// `dualpose convert` and `dualpose tangent` run as processes (docs/protocol.md §CLI) over the
// reference vectors, and the JSON-lines error behaviour.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "json_compare.hpp"

namespace dualpose::test {
namespace {

struct CliRun {
  int status = -1;
  std::vector<std::string> lines;  // stdout
  std::string err;                 // stderr
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `dualpose <args>` with `input` on stdin.
CliRun run_cli(const std::string& args, const std::string& input) {
  static int counter = 0;
  const std::string base =
      ::testing::TempDir() + "dualpose_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  std::ofstream(base + ".in") << input;
  const std::string command =
      std::string("'") + DUALPOSE_CLI + "' " + args + " < '" + base + ".in' > '" + base + ".out' 2> '" + base + ".err'";
  const int raw = std::system(command.c_str());
  CliRun run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::istringstream out(slurp(base + ".out"));
  for (std::string line; std::getline(out, line);) run.lines.push_back(line);
  run.err = slurp(base + ".err");
  for (const char* ext : {".in", ".out", ".err"}) std::remove((base + ext).c_str());
  return run;
}

std::string lines_of(const std::vector<Json>& objects) {
  std::string text;
  for (const Json& o : objects) text += o.dump() + "\n";
  return text;
}

const std::vector<std::string> kPlainForms{"dual_quaternion",     "dual_tensor", "matrix",
                                           "position_quaternion", "screw",       "exponential"};

TEST(CliConvert, RodriguesOrder3AllBranchesReproducesTheVectors) {
  const auto poses = read_json_lines(vectors_file("poses.jsonl"));
  std::vector<Json> input;
  for (const Json& p : poses) input.push_back(Json{{"position_quaternion", p["position_quaternion"]}});
  const CliRun run = run_cli("convert --to rodrigues --order 3 --all-branches", lines_of(input));
  EXPECT_EQ(run.status, 0) << run.err;
  ASSERT_EQ(run.lines.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Json out = Json::parse(run.lines[i]);
    const Json& branches = poses[i]["rodrigues_branches"]["3"];
    EXPECT_EQ(json_mismatch(out, Json{{"rodrigues", branches[0]}, {"rodrigues_branches", branches}}), "")
        << "line " << i;
  }
}

TEST(CliConvert, EveryOrderAndBranchFromEveryForm) {
  const auto poses = read_json_lines(vectors_file("poses.jsonl"));
  for (const std::string& from : kPlainForms) {
    std::vector<Json> input;
    for (const Json& p : poses) input.push_back(Json{{from, p[from]}});
    for (int n = 1; n <= 6; ++n) {
      const CliRun run =
          run_cli("convert --to rodrigues --order " + std::to_string(n) + " --all-branches", lines_of(input));
      EXPECT_EQ(run.status, 0) << run.err;
      ASSERT_EQ(run.lines.size(), poses.size());
      for (std::size_t i = 0; i < poses.size(); ++i)
        EXPECT_EQ(json_mismatch(Json::parse(run.lines[i])["rodrigues_branches"],
                                poses[i]["rodrigues_branches"][std::to_string(n)]),
                  "")
            << from << " line " << i << " order " << n;
    }
  }
}

TEST(CliConvert, EachFormToAllOthers) {
  const auto poses = read_json_lines(vectors_file("poses.jsonl"));
  std::map<std::string, std::vector<Json>> inputs;  // input form -> lines
  for (const Json& p : poses) {
    for (const std::string& from : kPlainForms) inputs[from].push_back(Json{{from, p[from]}});
    for (const auto& [n, branches] : p["rodrigues_branches"].items())
      for (const Json& b : branches)
        if (!b["singular"].get<bool>())
          inputs["rodrigues " + n + "/" + b["branch"].dump()].push_back(Json{{"rodrigues", b}});
  }
  std::string to;
  for (const std::string& name : kPlainForms) to += (to.empty() ? "" : ",") + name;
  for (const auto& [from, lines] : inputs) {
    if (lines.size() != poses.size()) continue;  // a branch singular for some pose: covered by the codec tests
    const CliRun run = run_cli("convert --to " + to, lines_of(lines));
    EXPECT_EQ(run.status, 0) << run.err;
    ASSERT_EQ(run.lines.size(), poses.size()) << from;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Json expected = Json::object();
      for (const std::string& name : kPlainForms) expected[name] = poses[i][name];
      EXPECT_EQ(json_mismatch(Json::parse(run.lines[i]), expected), "") << "from " << from << ", line " << i;
    }
  }
}

TEST(CliTangent, ReproducesTheVectors) {
  const auto cases = read_json_lines(vectors_file("tangent.jsonl"));
  std::map<int, std::vector<Json>> by_order;
  for (const Json& c : cases) by_order[c["order"].get<int>()].push_back(c);
  ASSERT_FALSE(by_order.empty());
  for (const auto& [n, group] : by_order) {
    std::vector<Json> input;
    for (const Json& c : group) input.push_back(Json{{"vector", c["vector"]}});
    const CliRun run = run_cli("tangent --order " + std::to_string(n), lines_of(input));
    EXPECT_EQ(run.status, 0) << run.err;
    ASSERT_EQ(run.lines.size(), group.size());
    for (std::size_t i = 0; i < group.size(); ++i)
      EXPECT_EQ(json_mismatch(Json::parse(run.lines[i]), Json{{"S", group[i]["S"]}, {"T", group[i]["T"]}}), "")
          << "order " << n << " case " << i;
  }
}

TEST(CliJsonLines, ABadLineYieldsAnErrorObjectAndTheToolGoesOn) {
  const std::string good = R"({"exponential":{"primal":[0,0,1],"dual":[1,0,0]}})";
  const CliRun run =
      run_cli("convert --to matrix", good + "\n" + R"({"matrix":[2,0,0,0]})" + "\nnot json\n\n" + good + "\n" +
                                         R"({"exponential":{"primal":[1e999,0,0],"dual":[0,0,0]}})" + "\n");
  EXPECT_NE(run.status, 0);
  ASSERT_EQ(run.lines.size(), 5u);
  EXPECT_TRUE(Json::parse(run.lines[0]).contains("matrix"));
  const Json bad = Json::parse(run.lines[1]);
  ASSERT_TRUE(bad.contains("error")) << run.lines[1];
  EXPECT_EQ(bad.size(), 1u);
  EXPECT_NE(bad["error"].get<std::string>().find("matrix: expected an array of 16 numbers"), std::string::npos) << bad;
  EXPECT_NE(Json::parse(run.lines[2])["error"].get<std::string>().find("invalid JSON"), std::string::npos);
  EXPECT_EQ(Json::parse(run.lines[3]), Json::parse(run.lines[0]));
  EXPECT_NE(run.err.find("line 2: matrix: expected an array of 16 numbers"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("line 3: invalid JSON"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("line 6: invalid JSON: [json.exception.out_of_range.406] number overflow"), std::string::npos)
      << run.err;  // an overflowing literal is refused by the parser, never read as infinity
}

TEST(CliJsonLines, TangentBadLine) {
  const CliRun run =
      run_cli("tangent --order 2", "{\"vector\":{\"primal\":[0,0,0],\"dual\":[0,0,0]}}\n{\"vector\":[1,2,3]}\n[]\n");
  EXPECT_NE(run.status, 0);
  ASSERT_EQ(run.lines.size(), 3u);
  EXPECT_TRUE(Json::parse(run.lines[0]).contains("S"));
  EXPECT_NE(Json::parse(run.lines[1])["error"].get<std::string>().find("vector: expected an object"),
            std::string::npos);
  EXPECT_NE(Json::parse(run.lines[2])["error"].get<std::string>().find("expected a JSON object"), std::string::npos);
}

TEST(CliArguments, UnknownNamesAndBadOrdersAreClearErrors) {
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"convert --to matrix,quaternion", "unknown parameterization \"quaternion\""},
           {"convert --to rodrigues --order 0", "--order"},
           {"convert --to rodrigues --order 17", "--order"},
           {"convert --to rodrigues --order two", "--order"},
           {"convert", "--to"},
           {"tangent", "--order"},
           {"tangent --order 0", "--order"},
           {"frobnicate", "subcommand"},
       }) {
    const CliRun run = run_cli(c.args, "");
    EXPECT_NE(run.status, 0) << c.args;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.args << ": " << run.err;
    EXPECT_TRUE(run.lines.empty()) << c.args;
  }
}

TEST(CliConvert, OutputKeysFollowTheRequestedOrder) {
  const CliRun run = run_cli("convert --to screw,dual_quaternion --order 2 --all-branches",
                             R"({"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})");
  EXPECT_EQ(run.status, 0) << run.err;
  ASSERT_EQ(run.lines.size(), 1u);
  EXPECT_EQ(run.lines[0], R"({"screw":{"angle":0.0,"displacement":0.0,"axis":null,"point":null,"pitch":null},)"
                          R"("dual_quaternion":{"real":[1.0,0.0,0.0,0.0],"dual":[0.0,0.0,0.0,0.0]},)"
                          R"("rodrigues_branches":[{"order":2,"branch":0,)"
                          R"("vector":{"primal":[0.0,0.0,0.0],"dual":[0.0,0.0,0.0]},"singular":false},)"
                          R"({"order":2,"branch":1,"vector":null,"singular":true}]})");
}

}  // namespace
}  // namespace dualpose::test
