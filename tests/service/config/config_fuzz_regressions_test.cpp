// Inputs the config fuzz harness (tests/fuzz/config_fuzz.cpp) broke service/config with, one test
// each, named by what went wrong; each input is also in tests/fuzz/corpus/config/crash-<what>.
#include "config/config.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace dualpose::service;

namespace {

std::string gap_file(const std::string& seconds) { return "[integrator]\nmax_gap_s = " + seconds + "\n"; }

// max_gap_s = 4e9 printed (--print-config) as 4000000000.0000005, read back 512 ns longer: the
// conversion went through 1e-9 and 1e9 in double.
TEST(ConfigFuzzRegressions, MaxGapPrintsBackToTheNanosecond) {
  for (const char* seconds : {"4e9", "8999999999.99", "123456.789123456", "0.25", "1e-9", "7.000000001"}) {
    const ServiceConfig read = parse_config(gap_file(seconds));
    const ServiceConfig again = parse_config(to_toml(read));
    EXPECT_EQ(again.integrator.max_gap_ns, read.integrator.max_gap_ns) << seconds;
  }
  EXPECT_EQ(parse_config(gap_file("4e9")).integrator.max_gap_ns, 4'000'000'000'000'000'000);
}

// max_gap_s = 1e-10 rounded to 0 ns and was refused as "integrator: max_gap_ns must be positive",
// naming a key the file does not have.
TEST(ConfigFuzzRegressions, MaxGapBelowOneNanosecondNamesTheKey) {
  try {
    parse_config(gap_file("1e-10"), "t.toml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "t.toml:2:13: integrator.max_gap_s must be at least 1e-9 (1 ns) and below 9e9");
  }
}

}  // namespace
