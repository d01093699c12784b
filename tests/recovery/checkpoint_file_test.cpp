// The checkpoint file (service/state/checkpoint.hpp): states round-trip bit for bit, and a file that is
// damaged in any byte, cut short or of another format is refused with a message, never half-read.
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "state/checkpoint.hpp"

#include <dualpose/state_codec.hpp>

namespace dualpose::it {
namespace {

namespace svc = dualpose::service;

/// `bodies` bodies, each after a few hundred random samples (real integrator states).
std::vector<svc::NamedState> random_states(int bodies, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  static const IntegratorConfig config{};
  static const HistoryConfig history{};
  HistoryPool pool;
  std::vector<svc::NamedState> out;
  for (int b = 0; b < bodies; ++b) {
    BodyTimeline t(config, history, pool);
    const int n = 2 + static_cast<int>(rng() % 300);
    for (int k = 1; k <= n; ++k) {
      const TwistSample s{1'000'000'000 + 1'000'000LL * k, static_cast<std::uint64_t>(k), Frame::Body,
                          DualVector{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))}};
      (void)t.push(s, 7);
    }
    out.push_back({"body-" + std::to_string(b), t.snapshot()});
  }
  return out;
}

TEST(CheckpointFile, RoundTripsEveryStateBitForBit) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const auto states = random_states(1 + static_cast<int>(seed % 7) * 10, seed);
    const std::vector<unsigned char> bytes = svc::encode_checkpoint(states, 123);
    const auto back = svc::decode_checkpoint(bytes.data(), bytes.size(), "mem");
    ASSERT_EQ(back.size(), states.size());
    for (std::size_t i = 0; i < states.size(); ++i) {
      EXPECT_EQ(back[i].body, states[i].body);
      EXPECT_TRUE(identical(back[i].state.core, states[i].state.core)) << states[i].body;
      EXPECT_EQ(back[i].state.session.source, states[i].state.session.source);
    }
  }
}

TEST(CheckpointFile, AnyDamagedByteIsRefused) {
  const auto states = random_states(3, 99);
  const std::vector<unsigned char> good = svc::encode_checkpoint(states, 5);
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::vector<unsigned char> bad = good;
    bad[i] ^= static_cast<unsigned char>(1u << (i % 8));
    EXPECT_THROW(svc::decode_checkpoint(bad.data(), bad.size(), "mem"), svc::CheckpointError) << "byte " << i;
  }
  for (std::size_t cut = 0; cut < good.size(); cut += 1 + cut / 3)
    EXPECT_THROW(svc::decode_checkpoint(good.data(), cut, "mem"), svc::CheckpointError) << "cut at " << cut;
}

TEST(CheckpointFile, TheMessageNamesTheFileAndTheProblem) {
  const std::vector<unsigned char> junk(64, 'x');
  try {
    svc::decode_checkpoint(junk.data(), junk.size(), "/var/lib/dualpose/state.dpck");
    FAIL() << "accepted junk";
  } catch (const svc::CheckpointError& e) {
    EXPECT_STREQ(e.what(), "/var/lib/dualpose/state.dpck: not a usable checkpoint: no \"DPCK\" magic");
  }
}

TEST(CheckpointFile, WrittenAtomicallyAndReadBack) {
  Scratch scratch;
  const std::string path = scratch.path("state.dpck");
  EXPECT_FALSE(svc::read_checkpoint(path).has_value()) << "a missing file is a first start";
  const auto first = random_states(4, 1), second = random_states(9, 2);
  svc::write_file_atomically(path, svc::encode_checkpoint(first, 1));
  svc::write_file_atomically(path, svc::encode_checkpoint(second, 2));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const auto back = svc::read_checkpoint(path);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->size(), second.size());
  EXPECT_TRUE(identical(back->back().state.core, second.back().state.core));
  // A crash between the temporary file and the rename leaves the last checkpoint whole.
  std::ofstream(path + ".tmp") << "half a checkpoint";
  EXPECT_EQ(svc::read_checkpoint(path)->size(), second.size());
}

TEST(CheckpointFile, AnUnwritableDirectoryThrowsAndKeepsNothingHalfWritten) {
  EXPECT_THROW(svc::write_file_atomically("/nonexistent-dir/state.dpck", {1, 2, 3}), std::system_error);
}

}  // namespace
}  // namespace dualpose::it
