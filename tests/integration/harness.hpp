#pragma once
/// @file integration/harness.hpp
/// Running the real dualposed and dualpose binaries from a test: a scratch directory, child
/// processes (client/process) with their streams in files, JSON-lines files, bitwise
/// comparison of JSON numbers.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "json/json_fwd.hpp"
#include "process/child_process.hpp"

namespace dualpose::it {

using namespace std::chrono_literals;
using json::Json;
using process::ChildProcess;

/// A fresh directory under $TMPDIR, removed (with its contents) by the destructor.
class Scratch {
 public:
  Scratch();
  ~Scratch();
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

 private:
  std::string dir_;
};

std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);
/// Every non-blank line of a file, parsed.
std::vector<Json> read_json_lines(const std::string& path);
void write_json_lines(const std::string& path, const std::vector<Json>& lines);
/// Polls the file until it contains `text`, or `timeout` passes.
bool wait_for_text(const std::string& path, const std::string& text, std::chrono::milliseconds timeout);

/// Fails the test (with the path of the first difference) unless `a` and `b` are the same JSON
/// value with every number bitwise equal (doubles compared as their 64-bit patterns).
void expect_bitwise_equal(const Json& a, const Json& b, const std::string& where = "");

/// The base fixture: skips unless inside `tools/netns.sh` (no packet may leave loopback); gives
/// each test a scratch directory, its own DDS domain id (domain_for) and the child environment (CYCLONEDDS_URI
/// is deploy/cyclonedds-loopback.xml when present).
class ProcessTest : public ::testing::Test {
 protected:
  void SetUp() override;

  /// dualposed --domain D ARGS..., stderr in <name>.log: the dualposed built beside the tests, or
  /// the one $DUALPOSE_TEST_DUALPOSED names (another build's, e.g. to see a test fail on the code
  /// before a fix: it speaks the same wire).
  ChildProcess start_service(const std::vector<std::string>& args = {}, const std::string& name = "dualposed");
  /// dualpose SUBCOMMAND --domain D ARGS..., stdin from `in` (a path or "" for /dev/null),
  /// stdout into <name>.out, stderr into <name>.err.
  ChildProcess start_cli(const std::vector<std::string>& args, const std::string& name, const std::string& in = "");
  /// `dualpose echo --topic T ... --count K --timeout S`, returned once it is matched to a writer.
  ChildProcess start_echo(const std::string& topic, std::uint64_t count, const std::string& name,
                          const std::vector<std::string>& extra = {});
  /// Runs the offline `dualpose integrate ARGS` over a file; its output lines.
  std::vector<Json> integrate_offline(const std::string& input, const std::vector<std::string>& args);
  /// Runs `dualpose send --wait-readers 1 --rate HZ` over a file to its end; expects exit 0.
  void send_file(const std::string& input, double rate_hz = 2000.0, const std::string& name = "send");
  /// Waits for a child to exit by itself; its status (fails the test on timeout).
  int wait_exit(ChildProcess& child, std::chrono::milliseconds timeout, const std::string& what);

  std::uint32_t domain_ = 0;  ///< domain_for(this test's full name)
  Scratch scratch_;
  ChildProcess::Options child_env_;
  /// Prepended to the argv of start_service and start_cli: a program that runs the rest, e.g.
  /// `bash tools/hosts.sh exec TAG h2` (another network namespace). Empty: run them directly.
  std::vector<std::string> launcher_;
};

/// The DDS domain id of a test: kFirstDomain + the rank of its full name "Suite.Name" among
/// every test of the binary (distinct per test, the same in every ctest job). ctest runs the
/// binaries side by side, so each suite has a range of its own (a shared domain is cross-talk):
///   20..79 tests/integration   80..89 tests/mcap process tests (Mcap), 90..99 (FlightRecorder)   100..104 tests/mcap
///   (node) 110..114 tests/foxglove (node)   120..139 tests/ros2 sinks   146 tests/python 160..179 tests/recovery
///   180..189 tests/ros2 wire   190..219 tests/security   220..229 tests/lcm
///   150..159 tests/recovery dead reader (no id above 232: Cyclone's ports would pass 65535)
inline constexpr std::uint32_t kFirstDomain = 20;
std::uint32_t domain_for(const std::string& full_name);
/// Every test's full name, sorted.
std::vector<std::string> all_test_names();

/// Twist samples in the JSON form of docs/protocol.md §Twist samples: `count` samples of each body, interleaved
/// (round-robin), 1 ms apart from stamp 10^9 ns, a smoothly varying twist, seq from `first_seq`.
std::vector<Json> twist_stream(const std::vector<std::string>& bodies, int count, const std::string& frame = "space",
                               std::uint64_t first_seq = 1);

}  // namespace dualpose::it
