// client/process/stop_signal: SIGINT and SIGTERM become a flag that ends a sleep early. The flag is
// process-wide and never clears, so each case sets it once (ctest runs every case in its own process).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>

#include "process/stop_signal.hpp"

namespace {

namespace dp = dualpose::process;
using namespace std::chrono_literals;

void expect_stop_ends_a_sleep_at_once() {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(dp::sleep_unless_stopped(30s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

TEST(StopSignal, ASleepRunsItsCourseWithoutAStop) {
  if (dp::stop_requested()) GTEST_SKIP() << "an earlier case of this process set the flag (run it alone)";
  dp::install_stop_handlers();
  EXPECT_TRUE(dp::sleep_unless_stopped(30ms));
}

TEST(StopSignal, SigtermSetsTheFlag) {
  dp::install_stop_handlers();
  ASSERT_EQ(std::raise(SIGTERM), 0);  // handled: the process goes on
  EXPECT_TRUE(dp::stop_requested());
  expect_stop_ends_a_sleep_at_once();
}

TEST(StopSignal, SigintSetsTheFlag) {
  dp::install_stop_handlers();
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_TRUE(dp::stop_requested());
  expect_stop_ends_a_sleep_at_once();
}

TEST(StopSignal, RequestStopSetsTheFlag) {
  dp::request_stop();
  EXPECT_TRUE(dp::stop_requested());
  expect_stop_ends_a_sleep_at_once();
}

TEST(StopSignal, SigpipeIsIgnored) {
  dp::install_stop_handlers();
  ASSERT_EQ(std::raise(SIGPIPE), 0);  // the default action would end the process here
}

}  // namespace
