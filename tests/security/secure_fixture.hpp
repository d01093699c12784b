#pragma once
/// @file security/secure_fixture.hpp
/// The fixture of the DDS Security tests: children started with an identity of the test PKI
/// (deploy/security/make-pki.sh, made at test time by the ctest fixture security.pki) and
/// deploy/security/cyclonedds-security.xml, this process with the read-only identity unless a
/// test names another before its first participant.
#include <filesystem>
#include <string>
#include <vector>

#include "harness.hpp"
#include "network_support.hpp"

namespace dualpose::it {

/// Domains of this binary: 190 + rank, away from the other suites' (integration 20.., LCM 220..);
/// the signed documents cover 0..230.
inline constexpr std::uint32_t kFirstSecureDomain = 190;
inline constexpr const char* kInstance = "secure-it";

class Secure : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    if (IsSkipped()) return;
    domain_ = domain_ - kFirstDomain + kFirstSecureDomain;
    ASSERT_LE(domain_, 230u) << "beyond the domains of the signed documents";
    ASSERT_TRUE(std::filesystem::exists(pki_ + "/governance.p7s"))
        << "no PKI in " << pki_ << ": run the ctest fixture security.pki";
    plain_uri_ = "file://" + std::string(DUALPOSE_SOURCE_DIR) + "/deploy/cyclonedds-loopback.xml";
    secure_uri_ =
        plain_uri_ + ",file://" + std::string(DUALPOSE_SOURCE_DIR) + "/deploy/security/cyclonedds-security.xml";
    // This process reads the status with the read-only identity.
    ::setenv("CYCLONEDDS_URI", secure_uri_.c_str(), 1);
    ::setenv("DUALPOSE_SECURITY_DIR", pki_.c_str(), 1);
    ::setenv("DUALPOSE_IDENTITY", "reader", 1);
    write_text(scratch_.path("fast-status.toml"), "[service]\nstatus_period_s = 0.2\n");
  }

  /// Runs `start` (a start_* or send_file call) with the children's environment of `identity`
  /// from the PKI in `dir`; an empty identity means no DDS Security at all.
  template <class Start>
  auto as(const std::string& identity, Start start, const std::string& dir = "") {
    const ScopedLaunch restore(child_env_, launcher_);
    if (!identity.empty()) {
      set_env(child_env_, "CYCLONEDDS_URI", secure_uri_);
      set_env(child_env_, "DUALPOSE_SECURITY_DIR", dir.empty() ? pki_ : dir);
      set_env(child_env_, "DUALPOSE_IDENTITY", identity);
    } else {
      set_env(child_env_, "CYCLONEDDS_URI", plain_uri_);
    }
    return start();
  }

  /// This process's identity from now on: before its first participant (Cyclone reads the
  /// configuration, and with it the identity, when a process's first participant of a domain is made).
  static void use_identity(const std::string& identity) { ::setenv("DUALPOSE_IDENTITY", identity.c_str(), 1); }

  ChildProcess service_as(const std::string& identity, const std::vector<std::string>& args, const std::string& name) {
    return as(identity, [&] { return start_service(args, name); });
  }
  ChildProcess cli_as(const std::string& identity, const std::vector<std::string>& args, const std::string& name,
                      const std::string& dir = "") {
    return as(
        identity, [&] { return start_cli(args, name); }, dir);
  }
  ChildProcess start_secure_service() {
    return as("service", [&] {
      return start_service({"--instance", kInstance, "--config", scratch_.path("fast-status.toml")});
    });
  }
  /// The service's status once it has counted `received` twists.
  dualpose_msg_ServiceStatus status_with(StatusWatch& watch, std::uint64_t received) {
    const auto s = watch.wait_for([&](const auto& st) { return st.twists_received == received; }, 20s);
    EXPECT_TRUE(s.has_value()) << "no status with twists_received = " << received << "\n"
                               << read_text(scratch_.path("dualposed.log"));
    return s.value_or(dualpose_msg_ServiceStatus{});
  }
  /// Feeds `count` samples of `body` as the full client; every pose read by `reader_identity`
  /// on dual_quaternion equals `dualpose integrate` bit for bit.
  void feed_and_read_exact(const std::string& body, int count, const std::string& reader_identity) {
    const std::string input = scratch_.path(body + ".jsonl");
    write_json_lines(input, twist_stream({body}, count, "body"));
    const std::vector<Json> expected = integrate_offline(input, {"--to", "dual_quaternion"});
    ChildProcess echo = as(reader_identity, [&] {
      return start_echo("dual_quaternion", static_cast<std::uint64_t>(count), "echo-" + reader_identity,
                        {"--body", body});
    });
    as("client", [&] { send_file(input, 2000.0, "send-" + body); });
    ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo-" + reader_identity + ".err"));
    const std::vector<Json> got = read_json_lines(scratch_.path("echo-" + reader_identity + ".out"));
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) expect_bitwise_equal(got[i], expected[i], "line " + std::to_string(i));
  }

  std::string pki_ = DUALPOSE_TEST_PKI_DIR, foreign_pki_ = DUALPOSE_TEST_FOREIGN_PKI_DIR;
  std::string plain_uri_, secure_uri_;
};

}  // namespace dualpose::it
