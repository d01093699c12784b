// Configuration: defaults are the contract's, deploy/dualposed.toml equals them, errors are one
// clear line, flags override single keys.
#include "config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

using namespace dualpose;
using namespace dualpose::service;

namespace {

CommandLine parse(std::vector<std::string> args) {
  args.insert(args.begin(), "dualposed");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return parse_command_line(static_cast<int>(argv.size()), argv.data());
}

std::string error_of(const std::string& toml) {
  try {
    validate(parse_config(toml, "t.toml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreTheContract) {
  const ServiceConfig c = parse({}).config;
  EXPECT_FALSE(c.domain.has_value());  // CYCLONEDDS_URI's, else 0
  EXPECT_EQ(c.prefix, "dualpose/");
  EXPECT_EQ(c.rodrigues_orders, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.topics.size(), 5u);
  EXPECT_EQ(c.integrator.method, Method::CayleyRk4);
  EXPECT_EQ(c.integrator.hold, Hold::Linear);
  EXPECT_EQ(c.integrator.order, 2);
  EXPECT_FALSE(c.lcm_enabled);
  EXPECT_EQ(c.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(c.instance.rfind("dualposed", 0), 0u);
  EXPECT_EQ(c.coalesce_us, 100.0);
}

TEST(Config, DeployFileDocumentsTheDefaults) {
  // deploy/dualposed.toml sets every key to its default: printing both must agree.
  ServiceConfig file = load_config(DUALPOSE_SOURCE_DIR "/deploy/dualposed.toml");
  ServiceConfig defaults;
  file.instance = defaults.instance = "x";
  EXPECT_EQ(to_toml(file), to_toml(defaults));
}

TEST(Config, RoundTripsThroughToml) {
  ServiceConfig c;
  c.domain = 7;
  c.prefix = "robot1/";
  c.instance = "unit";
  c.twist_depth = 5;
  c.twist_durability = dds::Durability::TransientLocal;
  c.topics = {dds::PoseKind::Screw, dds::PoseKind::DualQuaternion};
  c.rodrigues_orders = {3};
  c.coalesce_us = 0.0;
  c.integrator.method = Method::RodriguesRk4;
  c.integrator.hold = Hold::Cubic;
  c.integrator.order = 4;
  c.integrator.max_gap_ns = 250'000'000;
  c.integrator.gap_policy = GapPolicy::Hold;
  c.integrator.initial = Pose::from_rotation_position(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(1, 2, 3));
  c.lcm_enabled = true;
  c.log_level = "debug";
  const std::string text = to_toml(c);
  EXPECT_EQ(to_toml(parse_config(text)), text);
}

TEST(Config, ErrorsNameTheKeyAndPlace) {
  EXPECT_NE(error_of("[dds]\ntwist_dept = 3\n").find("t.toml:2:1: unknown key dds.twist_dept"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntwist_depth = \"3\"\n").find("dds.twist_depth must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntwist_depth = 0\n").find("dds.twist_depth"), std::string::npos);
  EXPECT_NE(error_of("[integrator]\nmethod = \"euler\"\n").find("integrator.method must be one of cayley-rk4"),
            std::string::npos);
  EXPECT_NE(error_of("[integrator]\norder = 17\n").find("integrator:"), std::string::npos);
  EXPECT_NE(error_of("[bogus]\n").find("unknown key bogus"), std::string::npos);
  EXPECT_NE(error_of("[dds\n").find("t.toml:1:"), std::string::npos);  // TOML syntax error
  EXPECT_NE(error_of("[dds]\nrodrigues_orders = [0]\n").find("rodrigues_orders"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntopics = [\"euler\"]\n").find("topics"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ndomain = 300\n").find("dds.domain"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ncoalesce_us = -1.0\n").find("dds.coalesce_us"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ncoalesce_us = 2e5\n").find("dds.coalesce_us"), std::string::npos);
  EXPECT_NE(error_of("[log]\nlevel = \"loud\"\n").find("log.level"), std::string::npos);
  EXPECT_NE(error_of("[integrator.initial]\norientation = [2.0, 0.0, 0.0, 0.0]\n").find("unit quaternion"),
            std::string::npos);
  // Every message is one line.
  EXPECT_EQ(error_of("[dds]\ntwist_dept = 3\n").find('\n'), std::string::npos);
}

TEST(Config, FlagsOverrideTheFile) {
  const std::string path = ::testing::TempDir() + "/dualposed_flags.toml";
  std::ofstream(path) << "[integrator]\norder = 3\nhold = \"forward\"\n[dds]\nprefix = \"a/\"\n";
  const ServiceConfig c =
      parse({"--config", path, "--order", "5", "--rodrigues-orders", "1,3,4", "--domain", "12", "--method",
             "cayley-exact", "--twist-depth", "8", "--log-level", "warn", "--coalesce-us", "0"})
          .config;
  EXPECT_EQ(c.integrator.order, 5);             // flag wins
  EXPECT_EQ(c.integrator.hold, Hold::Forward);  // file kept
  EXPECT_EQ(c.prefix, "a/");
  EXPECT_EQ(c.rodrigues_orders, (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(c.domain, 12u);
  EXPECT_EQ(c.integrator.method, Method::CayleyExact);
  EXPECT_EQ(c.twist_depth, 8);
  EXPECT_EQ(c.log_level, "warn");
  EXPECT_EQ(c.coalesce_us, 0.0);
}

TEST(Config, LcmFlagWithAndWithoutUrl) {
  EXPECT_TRUE(parse({"--lcm"}).config.lcm_enabled);
  EXPECT_EQ(parse({"--lcm"}).config.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  const ServiceConfig c = parse({"--lcm", "udpm://239.255.76.67:7670?ttl=0"}).config;
  EXPECT_TRUE(c.lcm_enabled);
  EXPECT_EQ(c.lcm_url, "udpm://239.255.76.67:7670?ttl=0");
}

// [foxglove] (issue 11)
TEST(Config, FoxgloveKeysAndFlag) {
  const ServiceConfig d = parse({}).config;
  EXPECT_FALSE(d.foxglove_enabled);
  EXPECT_EQ(d.foxglove_bind, "127.0.0.1");
  EXPECT_EQ(d.foxglove_port, 8765);
  EXPECT_EQ(d.foxglove_client_queue, 1024u);
  EXPECT_TRUE(parse({"--foxglove"}).config.foxglove_enabled);
  EXPECT_EQ(parse({"--foxglove"}).config.foxglove_port, 8765);
  EXPECT_EQ(parse({"--foxglove", "9000"}).config.foxglove_port, 9000);
  EXPECT_EQ(parse({"--foxglove", "0"}).config.foxglove_port, 0);
  const ServiceConfig f = parse_config("[foxglove]\nenabled = true\nbind = \"::1\"\nport = 1234\nclient_queue = 8\n");
  EXPECT_TRUE(f.foxglove_enabled);
  EXPECT_EQ(f.foxglove_bind, "::1");
  EXPECT_EQ(f.foxglove_port, 1234);
  EXPECT_EQ(f.foxglove_client_queue, 8u);
  EXPECT_EQ(to_toml(parse_config(to_toml(f))), to_toml(f));
  for (const char* bad : {"x", "65536", "-1", "80x"}) EXPECT_THROW(parse({"--foxglove", bad}), ConfigError) << bad;
  EXPECT_THROW(parse_config("[foxglove]\nport = 70000\n"), ConfigError);
  EXPECT_THROW(parse_config("[foxglove]\nprot = 1\n"), ConfigError);  // a typo is an error
  EXPECT_THROW(validate(parse_config("[foxglove]\nclient_queue = 0\n")), ConfigError);
  for (const char* bad : {"", "localhost", "127.0.0.256"})
    EXPECT_THROW(validate(parse_config(std::string("[foxglove]\nbind = \"") + bad + "\"\n")), ConfigError) << bad;
}

TEST(Config, BadFlagsAreConfigErrors) {
  EXPECT_THROW(parse({"--method", "euler"}), ConfigError);
  EXPECT_THROW(parse({"--order", "0"}), ConfigError);
  EXPECT_THROW(parse({"--rodrigues-orders", "1,x"}), ConfigError);
  EXPECT_THROW(parse({"--nope"}), ConfigError);
  EXPECT_THROW(parse({"--coalesce-us", "-5"}), ConfigError);
  EXPECT_THROW(parse({"--config", "/nonexistent/dualposed.toml"}), ConfigError);
  EXPECT_THROW(parse({"--instance", std::string(64, 'x')}), ConfigError);
}

}  // namespace
