// service/signals: SIGINT and SIGTERM are the service's for exactly as long as run() runs, also when
// its setup throws after they were installed (a handler left behind would write to the eventfd of a
// Waker that no longer exists).
#include "app/signals.hpp"
#include "app/service.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace ds = dualpose::service;

namespace {

using Handler = void (*)(int);

Handler handler_of(int sig) {
  struct sigaction now {};
  ::sigaction(sig, nullptr, &now);
  return now.sa_handler;
}

/// A handler of the test's own, so that "put back" is not confused with "left at the default".
extern "C" void test_handler(int) {}

class StopSignalsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    struct sigaction sa {};
    sa.sa_handler = test_handler;
    sigemptyset(&sa.sa_mask);
    ASSERT_EQ(::sigaction(SIGINT, &sa, &saved_int_), 0);
    ASSERT_EQ(::sigaction(SIGTERM, &sa, &saved_term_), 0);
  }
  void TearDown() override {
    ::sigaction(SIGINT, &saved_int_, nullptr);
    ::sigaction(SIGTERM, &saved_term_, nullptr);
  }
  struct sigaction saved_int_ {};
  struct sigaction saved_term_ {};
};

TEST_F(StopSignalsTest, ASignalSetsTheFlagAndWakesTheLoop) {
  const ds::Waker waker;
  const ds::StopSignals signals(waker);
  EXPECT_NE(handler_of(SIGINT), &test_handler);
  EXPECT_NE(handler_of(SIGTERM), &test_handler);
  EXPECT_FALSE(signals.stop_requested());
  EXPECT_FALSE(waker.wait(0));
  ASSERT_EQ(std::raise(SIGTERM), 0);
  EXPECT_TRUE(signals.stop_requested());
  EXPECT_TRUE(waker.wait(0));
  EXPECT_FALSE(waker.wait(0));  // the wakeups were cleared
}

TEST_F(StopSignalsTest, TheDestructorPutsBackThePreviousHandlers) {
  {
    const ds::Waker waker;
    const ds::StopSignals signals(waker);
    ASSERT_NE(handler_of(SIGINT), &test_handler);
  }
  EXPECT_EQ(handler_of(SIGINT), &test_handler);
  EXPECT_EQ(handler_of(SIGTERM), &test_handler);
}

TEST_F(StopSignalsTest, EachInstanceStartsWithoutAStopAndOnlyOneAtATime) {
  const ds::Waker waker;
  {
    const ds::StopSignals first(waker);
    ASSERT_EQ(std::raise(SIGINT), 0);
    EXPECT_TRUE(first.stop_requested());
    EXPECT_THROW(ds::StopSignals second(waker), std::logic_error);
    EXPECT_NE(handler_of(SIGINT), &test_handler);  // the failed second one changed nothing
  }
  const ds::StopSignals again(waker);  // a second run() in the same process
  EXPECT_FALSE(again.stop_requested());
}

// The regression: run() fails after installing its handlers (here an instance name too long for
// the status key, refused when the status writer is made, after the DDS participant). Inside
// tools/netns.sh only: run() joins a DDS domain.
TEST_F(StopSignalsTest, RunThatThrowsLeavesNoHandlerBehind) {
  if (const char* ns = std::getenv("DUALPOSE_IN_NETNS"); ns == nullptr || std::string(ns) != "1")
    GTEST_SKIP() << "run() opens DDS: only inside tools/netns.sh (a loopback-only namespace)";
  ::setenv("CYCLONEDDS_URI", "file://" DUALPOSE_SOURCE_DIR "/deploy/cyclonedds-loopback.xml", 0);
  ds::ServiceConfig config;
  config.domain = 18;  // tests/service/loopback_test uses 17, tests/integration 20 and up
  config.instance = std::string(100, 'x');
  config.log_level = spdlog::level::off;
  EXPECT_THROW(ds::run(config), std::invalid_argument);
  EXPECT_EQ(handler_of(SIGINT), &test_handler);
  EXPECT_EQ(handler_of(SIGTERM), &test_handler);
  // And the next StopSignals (the next run()) may be installed.
  const ds::Waker waker;
  EXPECT_NO_THROW(ds::StopSignals{waker});
}

}  // namespace
