// The .lcm matches the contract. The contract's LCM types are the code block of docs/protocol.md
// §LCM; this test reads that block, computes each type's fingerprint from it independently by
// LCM's fingerprint algorithm, and checks that
//   - the fingerprints lcm-gen put into the C++ classes (generated from idl/dualpose.lcm) equal them,
//   - the Java classes (the jar lcm-spy loads) carry the same ones,
//   - they are the values recorded below when the contract was fixed: the wire types cannot
//     change, not even with the doc and the .lcm changed together, without this test changing too.
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lcm/channels.hpp"

namespace {

/// The code block after "<!-- BEGIN lcm" in docs/protocol.md.
std::string contract_lcm_text() {
  std::ifstream f(DUALPOSE_PROTOCOL_DOC);
  if (!f) throw std::runtime_error("cannot read " DUALPOSE_PROTOCOL_DOC);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string doc = ss.str();
  const std::size_t marker = doc.find("<!-- BEGIN lcm");
  if (marker == std::string::npos) throw std::runtime_error(DUALPOSE_PROTOCOL_DOC ": no '<!-- BEGIN lcm' marker");
  const std::size_t open = doc.find("```", marker);
  const std::size_t body = doc.find('\n', open);
  const std::size_t close = doc.find("\n```", body);
  if (open == std::string::npos || body == std::string::npos || close == std::string::npos)
    throw std::runtime_error(DUALPOSE_PROTOCOL_DOC ": no code block after the lcm marker");
  return doc.substr(body + 1, close - body);
}

struct Member {
  std::string type, name;
  std::vector<std::string> dims;  // a number (a constant size) or a member's name (a variable one)
};
using Structs = std::map<std::string, std::vector<Member>>;

Structs parse(const std::string& text) {
  Structs out;
  const std::regex st(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex mem(R"(\s*(\w+)\s+(\w+)((?:\s*\[\s*\w+\s*\])*)\s*)");
  const std::regex dim(R"(\[\s*(\w+)\s*\])");
  for (std::sregex_iterator it(text.begin(), text.end(), st), end; it != end; ++it) {
    std::vector<Member> members;
    std::stringstream body((*it)[2].str());
    for (std::string decl; std::getline(body, decl, ';');) {
      if (decl.find_first_not_of(" \t\n") == std::string::npos) continue;
      std::smatch m;
      if (!std::regex_match(decl, m, mem)) throw std::runtime_error("cannot parse member '" + decl + "'");
      Member mb{m[1], m[2], {}};
      const std::string dims = m[3];
      for (std::sregex_iterator d(dims.begin(), dims.end(), dim); d != std::sregex_iterator(); ++d)
        mb.dims.push_back((*d)[1]);
      members.push_back(mb);
    }
    out[(*it)[1]] = members;
  }
  return out;
}

// LCM's fingerprint (lcmgen.c): a base hash over member names, primitive type names and
// dimensions (never the struct's or a nested type's name), plus the nested types' fingerprints,
// rotated left by one. The arithmetic right shift of a signed 64-bit value is part of it.
std::int64_t hash_update(std::int64_t v, char c) {
  const auto u = static_cast<std::uint64_t>(v);
  return static_cast<std::int64_t>(((u << 8) ^ static_cast<std::uint64_t>(v >> 55)) +
                                   static_cast<std::uint64_t>(static_cast<std::int64_t>(c)));
}
std::int64_t hash_string_update(std::int64_t v, const std::string& s) {
  v = hash_update(v, static_cast<char>(s.size()));
  for (char c : s) v = hash_update(v, c);
  return v;
}
bool primitive(const std::string& t) {
  static const std::set<std::string> p{"int8_t", "int16_t", "int32_t", "int64_t", "byte",
                                       "float",  "double",  "string",  "boolean"};
  return p.count(t) > 0;
}

std::uint64_t fingerprint(const Structs& s, const std::string& name) {
  std::int64_t v = 0x12345678;
  for (const Member& m : s.at(name)) {
    v = hash_string_update(v, m.name);
    if (primitive(m.type)) v = hash_string_update(v, m.type);
    v = hash_update(v, static_cast<char>(m.dims.size()));
    for (const std::string& d : m.dims) {
      const bool constant = std::isdigit(static_cast<unsigned char>(d.front())) != 0;
      v = hash_update(v, constant ? 0 : 1);  // LCM_CONST, LCM_VAR
      v = hash_string_update(v, d);
    }
  }
  auto h = static_cast<std::uint64_t>(v);
  for (const Member& m : s.at(name))
    if (!primitive(m.type)) h += fingerprint(s, m.type);
  return (h << 1) + (h >> 63);
}

template <class Msg>
std::uint64_t generated() {
  return static_cast<std::uint64_t>(Msg::getHash());
}

const std::map<std::string, std::uint64_t>& generated_fingerprints() {
  static const std::map<std::string, std::uint64_t> m{
      {"vector3_t", generated<dualpose::vector3_t>()},
      {"dual_vector3_t", generated<dualpose::dual_vector3_t>()},
      {"quaternion_t", generated<dualpose::quaternion_t>()},
      {"dual_quaternion_t", generated<dualpose::dual_quaternion_t>()},
      {"twist_t", generated<dualpose::twist_t>()},
      {"dual_quaternion_pose_t", generated<dualpose::dual_quaternion_pose_t>()},
      {"dual_tensor_pose_t", generated<dualpose::dual_tensor_pose_t>()},
      {"position_quaternion_pose_t", generated<dualpose::position_quaternion_pose_t>()},
      {"rodrigues_pose_t", generated<dualpose::rodrigues_pose_t>()},
      {"screw_pose_t", generated<dualpose::screw_pose_t>()},
      {"service_status_t", generated<dualpose::service_status_t>()},
      {"service_status2_t", generated<dualpose::service_status2_t>()},
      {"service_counters_t", generated<dualpose::service_counters_t>()},
  };
  return m;
}

TEST(LcmFingerprint, GeneratedCppMatchesContract) {
  const Structs contract = parse(contract_lcm_text());
  ASSERT_EQ(contract.size(), 13u);
  for (const auto& [name, members] : contract) {
    ASSERT_TRUE(generated_fingerprints().count(name)) << name << " is in the contract but not generated";
    EXPECT_EQ(generated_fingerprints().at(name), fingerprint(contract, name)) << name;
  }
}

// A known value, so that the algorithm above cannot drift together with lcm-gen: lcm-gen 1.3.1's
// base hash of vector3_t { double x; double y; double z; }.
TEST(LcmFingerprint, AlgorithmReproducesKnownBaseHash) {
  const std::uint64_t h = 0x573f2fdd2f76508fULL;
  EXPECT_EQ(fingerprint(parse("struct v { double x; double y; double z; }"), "v"), (h << 1) + (h >> 63));
}

// The fingerprints of the contract's types as fixed (lcm-gen 1.3.1, and the computation above, agreed
// on every one when they were recorded).
TEST(LcmFingerprint, ContractFingerprintsAreTheRecordedOnes) {
  const std::map<std::string, std::uint64_t> recorded{
      {"vector3_t", 0xae7e5fba5eeca11eULL},
      {"dual_vector3_t", 0x88195c5ec749a34eULL},
      {"quaternion_t", 0x365bdd4bf9100a1fULL},
      {"dual_quaternion_t", 0xfa40d7d8e0cc9603ULL},
      {"twist_t", 0xe5672839aa1d0005ULL},
      {"dual_quaternion_pose_t", 0x1a019f3bc6a76ad8ULL},
      {"dual_tensor_pose_t", 0xb94f731b459494bfULL},
      {"position_quaternion_pose_t", 0x34c50d3b8e039d99ULL},
      {"rodrigues_pose_t", 0x9a52019084ab32faULL},
      {"screw_pose_t", 0x3e206f23b33b9a53ULL},
      {"service_status_t", 0x8f4e86c86af7f1ccULL},
      {"service_status2_t", 0xb00c428ba9f64b1bULL},
      {"service_counters_t", 0xa01d6038a2155738ULL},
  };
  const Structs contract = parse(contract_lcm_text());
  std::map<std::string, std::uint64_t> computed;
  for (const auto& [name, members] : contract) computed[name] = fingerprint(contract, name);
  EXPECT_EQ(computed, recorded) << "docs/protocol.md §LCM changed a wire type: give it a new type name instead";
}

TEST(LcmFingerprint, JavaClassesMatchCppAndLcmSpyResolvesThem) {
  // The classpath tools/lcm-spy.sh gives lcm-spy (jchart2d: lcm-spy's own dependency).
  std::string cmd = std::string(DUALPOSE_JAVA) + " -cp " + DUALPOSE_LCM_SPY_CLASSPATH + " " + DUALPOSE_FINGERPRINT_JAVA;
  for (const auto& [name, fp] : generated_fingerprints()) cmd += " " + name;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_TRUE(pipe) << cmd;
  std::string out;
  std::array<char, 256> buf{};
  while (fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  std::map<std::string, std::uint64_t> java;
  std::stringstream lines(out);
  const std::regex row(R"((\w+) (-?\d+) (\S+))");  // other lines are lcm's own chatter
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    const std::string name = m[1], spy_class = m[3];
    java[name] = static_cast<std::uint64_t>(std::stoll(m[2]));
    // What lcm-spy decodes a message with: it looks the fingerprint up in the classpath's classes.
    EXPECT_EQ(spy_class, "dualpose." + name) << "lcm-spy's type database does not resolve " << name;
  }
  EXPECT_EQ(java, generated_fingerprints()) << "java said:\n" << out;
}

}  // namespace
