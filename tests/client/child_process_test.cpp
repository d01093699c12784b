// client/process/child_process: started programs, their exit statuses, redirected streams and
// environment, and that no child outlives its owner.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/types.h>
#include <unistd.h>

#include "process/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using dualpose::process::ChildProcess;
using namespace std::chrono_literals;

/// A file path under $TMPDIR unique to this process and `name`, removed by the destructor.
struct TempPath {
  explicit TempPath(const std::string& name)
      : path(fs::temp_directory_path() / ("dualpose_child_process_test." + std::to_string(::getpid()) + "." + name)) {}
  ~TempPath() { fs::remove(path); }
  fs::path path;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ChildProcess, ReportsTheExitStatus) {
  ChildProcess child({"/bin/sh", "-c", "exit 3"}, {});
  EXPECT_EQ(child.wait_for(10s), 3);
  EXPECT_FALSE(child.running());
  EXPECT_EQ(child.wait_for(0ms), 3);  // once reaped, the same status at once
}

TEST(ChildProcess, RedirectsStreamsAndSetsTheEnvironment) {
  const TempPath out("out"), in("in");
  std::ofstream(in.path) << "from stdin\n";
  ChildProcess::Options o;
  o.stdin_path = in.path;
  o.stdout_path = out.path;
  o.env = {{"DUALPOSE_CHILD_TEST", "value=with=equals"}, {"HOME", "/nonexistent-home"}};
  ChildProcess child({"/bin/sh", "-c", "read line; printf '%s|%s|%s' \"$line\" \"$DUALPOSE_CHILD_TEST\" \"$HOME\""}, o);
  ASSERT_EQ(child.wait_for(10s), 0);
  EXPECT_EQ(slurp(out.path), "from stdin|value=with=equals|/nonexistent-home");  // HOME replaced, not doubled
}

TEST(ChildProcess, StopInterruptsThenReportsTheSignal) {
  ChildProcess child({"/bin/sleep", "30"}, {});
  EXPECT_TRUE(child.running());
  EXPECT_EQ(child.stop(5s), 128 + SIGINT);
  EXPECT_FALSE(child.running());
}

TEST(ChildProcess, StopKillsAChildThatIgnoresSigint) {
  const TempPath ready("ready");
  // The shell ignores SIGINT, then says it is ready (so the signal cannot come before the trap).
  ChildProcess child({"/bin/sh", "-c", "trap '' INT; : > \"$0\"; while :; do sleep 0.05; done", ready.path}, {});
  for (int i = 0; i < 400 && !fs::exists(ready.path); ++i) ::usleep(5000);
  ASSERT_TRUE(fs::exists(ready.path));
  EXPECT_EQ(child.stop(200ms), 128 + SIGKILL);
}

TEST(ChildProcess, TheDestructorKillsAndReapsARunningChild) {
  pid_t pid = -1;
  {
    ChildProcess child({"/bin/sleep", "30"}, {});
    pid = child.pid();
    ASSERT_GT(pid, 0);
    ASSERT_EQ(::kill(pid, 0), 0);
  }
  EXPECT_EQ(::kill(pid, 0), -1);  // reaped: no such process (not even a zombie)
  EXPECT_EQ(errno, ESRCH);
}

TEST(ChildProcess, AMovedFromChildOwnsNothing) {
  ChildProcess a({"/bin/sh", "-c", "exit 7"}, {});
  ChildProcess b(std::move(a));
  EXPECT_EQ(a.pid(), -1);  // NOLINT(bugprone-use-after-move): checking the moved-from state
  EXPECT_FALSE(a.wait_for(0ms).has_value());
  EXPECT_EQ(b.wait_for(10s), 7);
}

TEST(ChildProcess, AProgramThatCannotStartThrowsNamingIt) {
  try {
    ChildProcess child({"/nonexistent/dualpose-no-such-program"}, {});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dualpose-no-such-program"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ChildProcess({}, {}), std::invalid_argument);
}

TEST(ExecutableDir, IsTheDirectoryOfThisTestBinary) {
  const fs::path dir = dualpose::process::executable_dir();
  EXPECT_TRUE(fs::is_regular_file(dir / "dualpose_client_tests")) << dir;
}

}  // namespace
