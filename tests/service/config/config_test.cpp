// Configuration: defaults are the contract's, deploy/dualposed.toml equals them, errors are one
// clear line, flags override single keys.
#include "config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/pipeline.hpp"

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

/// The message of the ConfigError the command line gives ("" if none).
std::string flag_error_of(std::vector<std::string> args) {
  try {
    parse(std::move(args));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// `text` in a scratch file; its path.
std::string scratch_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Config, DefaultsAreTheContract) {
  const ServiceConfig c = parse({}).config;
  EXPECT_FALSE(c.domain.has_value());  // CYCLONEDDS_URI's, else 0
  EXPECT_EQ(c.prefix, wire::kDefaultTopicPrefix);
  EXPECT_EQ(c.rodrigues_orders, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.topics.size(), 5u);
  EXPECT_EQ(c.integrator.method, Method::CayleyMagnus4);
  EXPECT_EQ(c.integrator.hold, Hold::Linear);
  EXPECT_EQ(c.integrator.order, 2);
  EXPECT_FALSE(c.lcm_enabled);
  EXPECT_EQ(c.lcm_url, wire::kDefaultLcmUrl);  // deploy/dualposed.toml spells it (DeployFileDocumentsTheDefaults)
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
  c.topics = {wire::PoseKind::Screw, wire::PoseKind::DualQuaternion};
  c.rodrigues_orders = {3};
  c.coalesce_us = 0.0;
  c.integrator.method = Method::RodriguesRk4;
  c.integrator.hold = Hold::Cubic;
  c.integrator.order = 4;
  c.integrator.max_gap_ns = 250'000'000;
  c.integrator.gap_policy = GapPolicy::Hold;
  c.integrator.initial = Pose::from_rotation_position(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(1, 2, 3));
  c.history.history_s = 2.0;
  c.history.max_samples = 4096;
  c.history.reorder_window_s = 0.05;
  c.lcm_enabled = true;
  c.log_level = spdlog::level::debug;
  const std::string text = to_toml(c);
  EXPECT_EQ(to_toml(parse_config(text)), text);
}

TEST(Config, ErrorsNameTheKeyAndPlace) {
  EXPECT_NE(error_of("[dds]\ntwist_dept = 3\n").find("t.toml:2:1: unknown key dds.twist_dept"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntwist_depth = \"3\"\n").find("dds.twist_depth must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntwist_depth = 0\n").find("dds.twist_depth"), std::string::npos);
  EXPECT_NE(error_of("[integrator]\nmethod = \"euler\"\n").find("integrator.method must be one of cayley-rk4"),
            std::string::npos);
  EXPECT_NE(error_of("[integrator]\norder = 17\n").find("integrator.order:"), std::string::npos);
  EXPECT_NE(error_of("[bogus]\n").find("unknown key bogus"), std::string::npos);
  EXPECT_NE(error_of("[dds\n").find("t.toml:1:"), std::string::npos);  // TOML syntax error
  EXPECT_NE(error_of("[dds]\nrodrigues_orders = [0]\n").find("rodrigues_orders"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ntopics = [\"euler\"]\n").find("topics"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ndomain = 300\n").find("dds.domain"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ncoalesce_us = -1.0\n").find("dds.coalesce_us"), std::string::npos);
  EXPECT_NE(error_of("[dds]\ncoalesce_us = 2e5\n").find("dds.coalesce_us"), std::string::npos);
  EXPECT_NE(error_of("[log]\nlevel = \"loud\"\n").find("log.level"), std::string::npos);
  EXPECT_NE(error_of("[integrator]\nhistory_s = -1.0\n").find("t.toml:2:13: integrator.history_s"), std::string::npos);
  EXPECT_NE(error_of("[integrator]\nhistory_s = 0.1\nreorder_window_s = 0.2\n").find("integrator.reorder_window_s"),
            std::string::npos);
  EXPECT_NE(error_of("[integrator]\nhistory_max_samples = 8\n").find("integrator.history_max_samples"),
            std::string::npos);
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
  EXPECT_EQ(c.log_level, spdlog::level::warn);
  EXPECT_EQ(c.coalesce_us, 0.0);
}

TEST(Config, ShardKeyFlagAndTheirNeeds) {
  EXPECT_EQ(ServiceConfig{}.shard, ShardMode::Off);
  EXPECT_EQ(parse_config("[service]\nshard = \"auto\"\n", "t.toml").shard, ShardMode::Auto);
  const ServiceConfig c = parse({"--shard", "--liveliness-lease", "0.5", "--instance", "s1"}).config;
  EXPECT_EQ(c.shard, ShardMode::Auto);
  EXPECT_NE(error_of("[service]\nshard = \"on\"\n").find("service.shard must be one of off"), std::string::npos);
  EXPECT_NE(error_of("[service]\nshard = true\n").find("service.shard must be a string"), std::string::npos);
  // Members are the shards' alive state writers: no lease, no membership.
  EXPECT_NE(error_of("[service]\nshard = \"auto\"\n").find("service.shard: needs dds.liveliness_lease_s > 0"),
            std::string::npos);
  EXPECT_NE(flag_error_of({"--shard"}).find("--shard: needs dds.liveliness_lease_s > 0"), std::string::npos);
  EXPECT_NE(error_of("[dds]\nliveliness_lease_s = 0.5\n[service]\nshard = \"auto\"\nstandby = true\n")
                .find("cannot be combined with service.standby"),
            std::string::npos);
  EXPECT_EQ(error_of("[dds]\nliveliness_lease_s = 0.5\n[service]\nshard = \"auto\"\n"), "");
}

// [service] record, record_max_bytes, record_keep_files: the flight recorder.
TEST(Config, RecordKeysFlagsAndTheirNeeds) {
  const ServiceConfig d = parse({}).config;
  EXPECT_EQ(d.record, "");  // off
  EXPECT_EQ(d.record_max_bytes, 0u);
  EXPECT_EQ(d.record_keep_files, 0u);
  const ServiceConfig f =
      parse_config("[service]\nrecord = \"/data/run.mcap\"\nrecord_max_bytes = 65536\nrecord_keep_files = 3\n");
  EXPECT_EQ(f.record, "/data/run.mcap");
  EXPECT_EQ(f.record_max_bytes, 65536u);
  EXPECT_EQ(f.record_keep_files, 3u);
  EXPECT_EQ(to_toml(parse_config(to_toml(f))), to_toml(f));
  const ServiceConfig c = parse({"--record", "x.mcap", "--record-max-bytes", "4096", "--record-keep", "2"}).config;
  EXPECT_EQ(c.record, "x.mcap");
  EXPECT_EQ(c.record_max_bytes, 4096u);
  EXPECT_EQ(c.record_keep_files, 2u);
  EXPECT_EQ(c.sources.name("service.record"), "--record");

  EXPECT_NE(flag_error_of({"--record-max-bytes", "65536"}).find("--record-max-bytes: needs service.record"),
            std::string::npos);
  EXPECT_NE(flag_error_of({"--record", "x.mcap", "--record-max-bytes", "4095"})
                .find("--record-max-bytes: must be in [4096, 9223372036854775807], got 4095"),
            std::string::npos);
  EXPECT_NE(flag_error_of({"--record", "x.mcap", "--record-max-bytes", "9223372036854775808"})
                .find("--record-max-bytes: must be in [4096"),
            std::string::npos);
  EXPECT_NE(flag_error_of({"--record", "x.mcap", "--record-keep", "2"})
                .find("--record-keep: needs service.record_max_bytes > 0"),
            std::string::npos);
  EXPECT_NE(error_of("[service]\nrecord = \"x.mcap\"\nrecord_keep_files = 2\n")
                .find("t.toml:3:21: service.record_keep_files: needs service.record_max_bytes > 0"),
            std::string::npos)
      << error_of("[service]\nrecord = \"x.mcap\"\nrecord_keep_files = 2\n");
  EXPECT_NE(error_of("[service]\nrecord_max_bytes = -1\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("[service]\nrecord = 5\n").find("service.record must be a string"), std::string::npos);
  for (const char* bad : {"x", "-1", "1e6"}) EXPECT_THROW(parse({"--record-keep", bad}), ConfigError) << bad;
}

TEST(Config, LcmFlagWithAndWithoutUrl) {
  EXPECT_TRUE(parse({"--lcm"}).config.lcm_enabled);
  EXPECT_EQ(parse({"--lcm"}).config.lcm_url, wire::kDefaultLcmUrl);
  const ServiceConfig c = parse({"--lcm", "udpm://239.255.76.67:7670?ttl=0"}).config;
  EXPECT_TRUE(c.lcm_enabled);
  EXPECT_EQ(c.lcm_url, "udpm://239.255.76.67:7670?ttl=0");
}

// [foxglove]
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

namespace {

// ---- every error names its source: file:line:column: key, or the flag -------------------------

TEST(ConfigSource, RangeErrorsInTheFileNameItsPositionAndKey) {
  // The position is the value's: line, then column (1-based).
  const std::pair<const char*, const char*> cases[] = {
      {"[dds]\ntwist_depth = 0\n", "t.toml:2:15: dds.twist_depth: must be >= 1, got 0"},
      {"[dds]\ndomain = 300\n", "t.toml:2:10: dds.domain: must be in [0, 232], got 300"},
      {"[dds]\nprefix = \"\"\n", "t.toml:2:10: dds.prefix: must not be empty"},
      {"[dds]\ntopics = []\n", "t.toml:2:10: dds.topics: at least one pose topic is needed"},
      {"[dds]\nrodrigues_orders = [1, 0]\n", "t.toml:2:20: dds.rodrigues_orders: must be in [1, 16], got 0"},
      {"[dds]\ncoalesce_us = 2e5\n", "t.toml:2:15: dds.coalesce_us: must be in [0, 100000], got 200000"},
      {"[integrator]\norder = 17\n", "t.toml:2:9: integrator.order: must be in 1..16, got 17"},
      {"[integrator]\nmax_step_s = 1e-9\n",
       "t.toml:2:14: integrator.max_step_s: must be finite and at least 1e-06 s, got 1e-09"},
      {"[integrator]\nmax_step_angle = 0.0\n", "t.toml:2:18: integrator.max_step_angle: must be finite and at least"},
      {"[integrator]\nmax_angular_rate = -1.0\n", "t.toml:2:20: integrator.max_angular_rate: must be positive"},
      {"[service]\nmax_bodies = 0\n", "t.toml:2:14: service.max_bodies: must be >= 1"},
      {"[service]\nstatus_period_s = 0.0\n", "t.toml:2:19: service.status_period_s: must be in [0.01, 3600], got 0"},
      {"[service]\nshutdown_ack_timeout_s = 61.0\n", "t.toml:2:26: service.shutdown_ack_timeout_s: must be in [0, 60]"},
      {"[service]\nbody_idle_s = -0.5\n", "t.toml:2:15: service.body_idle_s: must be in [0, 86400], got -0.5"},
      {"[service]\nbody_idle_s = 1e5\n", "t.toml:2:15: service.body_idle_s: must be in [0, 86400], got 100000"},
      {"[service]\nbody_idle_s = nan\n", "t.toml:2:15: service.body_idle_s: must be in [0, 86400], got nan"},
      {"[service]\nbody_idle_s = inf\n", "t.toml:2:15: service.body_idle_s: must be in [0, 86400], got inf"},
      {"[log]\nqueue_size = 8\n", "t.toml:2:14: log.queue_size: must be >= 16, got 8"},
      {"[lcm]\nurl = \"\"\n", "t.toml:2:7: lcm.url: must not be empty"},
  };
  for (const auto& [toml, want] : cases) EXPECT_EQ(error_of(toml).rfind(want, 0), 0u) << error_of(toml);
}

TEST(ConfigSource, ParseErrorsInTheFileNameItsPositionAndKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"[dds]\ntwist_depth = \"3\"\n", "t.toml:2:15: dds.twist_depth must be an integer"},
      {"[dds]\ndomain = -1\n", "t.toml:2:10: dds.domain is out of range"},
      {"[dds]\ntopics = [\"screw\", \"euler\"]\n",
       "t.toml:2:20: dds.topics must hold names, each one of dual_quaternion"},
      {"[integrator]\nhold = \"zero\"\n",
       "t.toml:2:8: integrator.hold must be one of forward, backward, linear, cubic"},
      {"[integrator]\nmax_gap_s = 0.0\n",
       "t.toml:2:13: integrator.max_gap_s must be at least 1e-9 (1 ns) and below 9e9"},
      {"[integrator.initial]\nposition = [1.0]\n", "t.toml:2:12: integrator.initial.position needs 3 numbers"},
      {"[integrator.initial]\norientation = [2.0, 0.0, 0.0, 0.0]\n",
       "t.toml:2:15: integrator.initial.orientation must be a finite unit quaternion"},
      {"[service]\nbody_idle_s = \"1\"\n", "t.toml:2:15: service.body_idle_s must be a number"},
      {"[log]\nlevel = \"loud\"\n",
       "t.toml:2:9: log.level must be one of trace, debug, info, warn, error, critical, off"},
      {"[dds]\ntwist_dept = 3\n", "t.toml:2:1: unknown key dds.twist_dept"},
      // A float in an integer array is refused before any conversion (9e91 does not fit any integer).
      {"[dds]\nrodrigues_orders = [9e91]\n", "t.toml:2:21: dds.rodrigues_orders must hold integers"},
      {"[dds]\nrodrigues_orders = [99999999999]\n", "t.toml:2:21: dds.rodrigues_orders is out of range"},
      {"[integrator.initial]\nposition = [\"x\", 0, 0]\n",
       "t.toml:2:13: integrator.initial.position must hold numbers"},
  };
  for (const auto& [toml, want] : cases) EXPECT_EQ(error_of(toml).rfind(want, 0), 0u) << error_of(toml);
}

TEST(ConfigSource, FlagErrorsNameTheFlag) {
  const std::pair<std::vector<std::string>, const char*> cases[] = {
      {{"--twist-depth", "0"}, "--twist-depth: must be >= 1, got 0"},
      {{"--domain", "300"}, "--domain: must be in [0, 232], got 300"},
      {{"--domain", "x"}, "--domain: \"x\" is not an integer"},
      {{"--domain", "99999999999"}, "--domain: \"99999999999\" is out of range"},
      {{"--order", "0"}, "--order: must be in 1..16, got 0"},
      {{"--method", "euler"},
       "--method: \"euler\" is not one of cayley-rk4, cayley-exact, rodrigues-rk4, cayley-magnus4"},
      {{"--hold", "zero"}, "--hold: \"zero\" is not one of forward, backward, linear, cubic"},
      {{"--twist-durability", "durable"}, "--twist-durability: \"durable\" is not one of volatile, transient-local"},
      {{"--topics", "screw,euler"}, "--topics: \"euler\" is not one of dual_quaternion, dual_tensor"},
      {{"--rodrigues-orders", "1,x"}, "--rodrigues-orders: \"x\" is not an integer"},
      {{"--rodrigues-orders", "1,17"}, "--rodrigues-orders: must be in [1, 16], got 17"},
      {{"--coalesce-us", "-5"}, "--coalesce-us: must be in [0, 100000], got -5"},
      {{"--max-bodies", "0"}, "--max-bodies: must be >= 1"},
      {{"--body-idle-s", "-1"}, "--body-idle-s: must be in [0, 86400], got -1"},
      {{"--body-idle-s", "x"}, "--body-idle-s: \"x\" is not a number"},
      {{"--body-idle-s", "0.5"}, ""},
      {{"--log-level", "loud"}, "--log-level: \"loud\" is not one of trace, debug"},
      {{"--instance", std::string(64, 'x')}, "--instance: at most 63 bytes, got 64"},
      {{"--prefix", ""}, "--prefix: must not be empty"},
      {{"--lcm", ""}, ""},  // --lcm alone or empty: the contract URL
  };
  for (const auto& [args, want] : cases) {
    const std::string got = flag_error_of(args);
    if (*want == '\0')
      EXPECT_EQ(got, "") << args[0];
    else
      EXPECT_EQ(got.rfind(want, 0), 0u) << got;
  }
}

TEST(ConfigSource, AFlagOverridingTheFileIsTheSourceAndTheFileIsNamedOtherwise) {
  const std::string path =
      scratch_file("dualposed_sources.toml", "[integrator]\norder = 3\n\n[dds]\ntwist_depth = 0\n");
  // The file's bad twist_depth is named by file, line and column...
  EXPECT_EQ(flag_error_of({"--config", path}).rfind(path + ":5:15: dds.twist_depth: must be >= 1", 0), 0u);
  // ...unless a flag sets it: then the flag is the source, of the error or of nothing.
  EXPECT_EQ(flag_error_of({"--config", path, "--twist-depth", "-2"}).rfind("--twist-depth: must be >= 1", 0), 0u);
  EXPECT_EQ(flag_error_of({"--config", path, "--twist-depth", "4"}), "");
  EXPECT_EQ(flag_error_of({"--config", path, "--twist-depth", "4", "--order", "99"}).rfind("--order: ", 0), 0u);
}

TEST(ConfigSource, IntegratorErrorsBlameTheKeyThatWasSet) {
  // A gap limit of 1e4 s in 1 ms substeps would take 1e7 substeps per sample: the key set is named.
  EXPECT_EQ(error_of("[integrator]\nmax_gap_s = 1e4\n")
                .rfind("t.toml:2:13: integrator.max_gap_s: an interval of up to "
                       "10000 s (the gap limit) in substeps of max_step_s",
                       0),
            0u)
      << error_of("[integrator]\nmax_gap_s = 1e4\n");
  EXPECT_EQ(error_of("[integrator]\nmax_step_s = 1e-4\nmax_gap_s = 1e3\n")
                .rfind("t.toml:2:14: integrator.max_step_s: an interval of up to 1000 s", 0),
            0u);
  // 1 s at 1e7 rad/s in 0.25 rad substeps: 4e7 substeps.
  const std::string rate = error_of("[integrator]\nmax_angular_rate = 1e7\n");
  EXPECT_EQ(rate.rfind("t.toml:2:20: integrator.max_angular_rate: ", 0), 0u) << rate;
  EXPECT_NE(rate.find("4e+07 substeps per sample, more than the 1e+06 allowed"), std::string::npos) << rate;
  // Within the bound the same keys are fine.
  EXPECT_EQ(error_of("[integrator]\nmax_gap_s = 100.0\nmax_step_s = 1e-3\nmax_angular_rate = 1e3\n"), "");
}

// ---- bug: log.reject_interval_s accepted inf and values beyond int64 nanoseconds ----------------

TEST(ConfigBounds, RejectIntervalIsBoundedToAnHour) {
  for (const char* bad : {"inf", "nan", "1e10", "9.3e9", "3600.5", "-1.0"}) {
    const std::string toml = std::string("[log]\nreject_interval_s = ") + bad + "\n";
    EXPECT_EQ(error_of(toml).rfind("t.toml:2:21: log.reject_interval_s: must be in [0, 3600]", 0), 0u)
        << error_of(toml);
  }
  EXPECT_EQ(error_of("[log]\nreject_interval_s = 3600.0\n"), "");
  EXPECT_EQ(error_of("[log]\nreject_interval_s = 0.0\n"), "");  // every rejection logged
}

TEST(ConfigBounds, RateLimitIntervalsNeverOverflow) {
  // The pipeline's and the LCM bridge's conversion clamp whatever they are given, so that now +
  // interval stays far from INT64_MAX even if a caller skips validate().
  EXPECT_EQ(log_interval_ns(1.0), 1'000'000'000);
  EXPECT_EQ(log_interval_ns(0.0), 0);
  EXPECT_EQ(log_interval_ns(std::numeric_limits<double>::infinity()), 3'600'000'000'000);
  EXPECT_EQ(log_interval_ns(1e300), 3'600'000'000'000);
  EXPECT_EQ(log_interval_ns(-5.0), 0);
  EXPECT_EQ(log_interval_ns(std::nan("")), 0);
  EXPECT_LT(steady_ns(), std::numeric_limits<std::int64_t>::max() - log_interval_ns(1e300));
}

// ---- bug: max_step_s and max_step_angle had no lower bound (10^12 substeps per sample) ----------

TEST(ConfigBounds, StepsHaveALowerBoundAndSubstepsPerSampleAreBounded) {
  EXPECT_NE(error_of("[integrator]\nmax_step_s = 1e-7\n").find("at least 1e-06 s"), std::string::npos);
  EXPECT_NE(error_of("[integrator]\nmax_step_angle = 1e-9\n").find("at least 1e-06 rad"), std::string::npos);
  // At the lower bound the default gap limit (1 s) would allow 1e6 substeps: still too many with
  // the default angle bound at the default rate limit, so both keys matter.
  EXPECT_EQ(error_of("[integrator]\nmax_step_s = 2e-6\n"), "");
  EXPECT_NE(error_of("[integrator]\nmax_step_angle = 1e-3\n").find("substeps per sample"), std::string::npos);
  EXPECT_EQ(error_of("[integrator]\nmax_step_angle = 1e-3\nmax_angular_rate = 100.0\n"), "");
}

}  // namespace
