// DDS Security (issue 10, item 1): dualposed and the CLI with the identities and signed documents
// of deploy/security/make-pki.sh (made at test time by the ctest fixture security.pki) and
// deploy/security/cyclonedds-security.xml, over real Cyclone DDS with its security plugins, inside
// the loopback-only namespace.
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "secure_fixture.hpp"

namespace dualpose::it {
namespace {

namespace fs = std::filesystem;

// The full client's twists reach the service and its poses come back, encrypted, bit for bit
// those of `dualpose integrate`.
TEST_F(Secure, PermittedClientSendsTwistsAndReadsPoses) {
  ChildProcess service = start_secure_service();
  feed_and_read_exact("arm", 300, "client");
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  EXPECT_EQ(status_with(watch, 300).twists_rejected, 0u);
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
}

// The read-only identity reads every pose, and the status (this process is that identity); its
// `dualpose send` is refused with one clear line and a non-zero exit, and nothing it tried counts.
TEST_F(Secure, ReadOnlyClientReadsPosesButCannotPublishTwists) {
  ChildProcess service = start_secure_service();
  feed_and_read_exact("wrist", 200, "reader");
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  status_with(watch, 200);

  ChildProcess send = cli_as(
      "reader",
      {"send", "--motion", "screw", "--rate", "500", "--count", "100", "--wait-readers", "1", "--wait-timeout", "5"},
      "send-readonly");
  EXPECT_NE(wait_exit(send, 30s, "read-only send"), 0);
  // One line of the CLI's own. Cyclone may add a warning of its own while the participant goes
  // (a remote participant's announcement that arrives after it has been deleted): those lines
  // carry Cyclone's "<seconds> [<domain>] <thread>:" prefix.
  std::vector<std::string> own;
  for (const std::string& line : lines_of(read_text(scratch_.path("send-readonly.err"))))
    if (!std::regex_search(line, std::regex(R"(^\d+\.\d+ \[\d+\] )"))) own.push_back(line);
  ASSERT_EQ(own.size(), 1u) << read_text(scratch_.path("send-readonly.err"));
  EXPECT_EQ(own[0].rfind("dualpose: error: ", 0), 0u) << own[0];
  EXPECT_NE(own[0].find("dualpose/twist"), std::string::npos) << own[0];
  EXPECT_NE(own[0].find("not allowed by DDS Security"), std::string::npos) << own[0];

  const auto later = watch.next(3, 10s);
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(later->twists_received, 200u);
  EXPECT_EQ(later->bodies, 1u);
  EXPECT_EQ(service.stop(10s), 0);
}

// A participant without credentials, and one with an identity of another CA, see no reader or
// writer of the service, get no pose, and their twists do not reach it: the counters, read by a
// permitted reader, stay where the permitted client left them.
TEST_F(Secure, OutsidersDiscoverNothingAndCannotInject) {
  ChildProcess service = start_secure_service();
  feed_and_read_exact("arm", 50, "client");  // a body with a pose, for the outsiders to try to read
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  status_with(watch, 50);

  struct Outsider {
    const char* name;
    std::string identity, dir;
  };
  for (const Outsider& o : {Outsider{"plain", "", ""}, Outsider{"foreign", "client", foreign_pki_}}) {
    SCOPED_TRACE(o.name);
    const std::string n = o.name;
    // Discovery: no matched twist reader, no matched pose writer, no pose.
    ChildProcess wait =
        cli_as(o.identity, {"send", "--motion", "screw", "--count", "1", "--wait-readers", "1", "--wait-timeout", "3"},
               n + "-wait", o.dir);
    ChildProcess echo = cli_as(o.identity, {"echo", "--topic", "dual_quaternion", "--count", "1", "--timeout", "3"},
                               n + "-echo", o.dir);
    EXPECT_NE(wait_exit(wait, 30s, "send --wait-readers"), 0);
    EXPECT_NE(read_text(scratch_.path(n + "-wait.err")).find("no 1 matched reader"), std::string::npos)
        << read_text(scratch_.path(n + "-wait.err"));
    EXPECT_EQ(wait_exit(echo, 30s, "echo"), 1);
    EXPECT_EQ(read_text(scratch_.path(n + "-echo.out")), "");
    EXPECT_EQ(read_text(scratch_.path(n + "-echo.err")).find("matched 1"), std::string::npos);
    // Injection: 300 twists written blindly (no wait), to a body the service knows.
    ChildProcess inject =
        cli_as(o.identity, {"send", "--motion", "screw", "--name", "arm", "--rate", "1000", "--count", "300"},
               n + "-inject", o.dir);
    EXPECT_EQ(wait_exit(inject, 30s, "blind send"), 0) << read_text(scratch_.path(n + "-inject.err"));
  }
  const auto later = watch.next(3, 10s);
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(later->twists_received, 50u);
  EXPECT_EQ(later->twists_rejected, 0u);
  EXPECT_EQ(later->bodies, 1u);
  const std::string log = read_text(scratch_.path("dualposed.log"));
  EXPECT_EQ(count_of(log, "twist publisher matched"), 1u) << log;  // the permitted client only
  EXPECT_EQ(service.stop(10s), 0);
}

// README "Security", issuing a new client identity: `make-pki.sh DIR issue NAME client` with the
// same CAs gives an identity the running service accepts without a restart.
TEST_F(Secure, NewlyIssuedClientIdentityIsAccepted) {
  const std::string dir = scratch_.path("pki");
  fs::create_directory(dir);
  for (const char* f :
       {"identity_ca.pem", "identity_ca.key", "permissions_ca.pem", "permissions_ca.key", "governance.p7s"})
    fs::copy_file(pki_ + "/" + f, dir + "/" + f);
  ChildProcess service = start_secure_service();
  ChildProcess issue({"/bin/bash", std::string(DUALPOSE_SOURCE_DIR) + "/deploy/security/make-pki.sh", dir, "issue",
                      "robot-7", "client"},
                     {"/dev/null", scratch_.path("issue.out"), scratch_.path("issue.err"), {}});
  ASSERT_EQ(wait_exit(issue, 60s, "make-pki.sh issue"), 0) << read_text(scratch_.path("issue.err"));
  for (const char* f : {"identity.pem", "identity.key", "permissions.p7s"})
    EXPECT_TRUE(fs::exists(dir + "/robot-7/" + f)) << f;

  const std::string input = scratch_.path("robot.jsonl");
  write_json_lines(input, twist_stream({"robot-7"}, 40, "space"));
  as(
      "robot-7", [&] { send_file(input, 2000.0, "send-robot"); }, dir);
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  EXPECT_EQ(status_with(watch, 40).bodies, 1u);
  EXPECT_EQ(service.stop(10s), 0);
}

}  // namespace
}  // namespace dualpose::it
