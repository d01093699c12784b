// The twist sample codec (client/json/twist_json.hpp).
#include <cstdint>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "json/twist_json.hpp"

namespace dualpose::json {
namespace {

TEST(TwistCodec, RoundTripsThroughText) {
  TwistSample sample;
  sample.stamp_ns = std::numeric_limits<std::int64_t>::min();
  sample.seq = std::numeric_limits<std::uint64_t>::max();
  sample.frame = Frame::Body;
  sample.twist = DualVector{{0.1, -0.2, 1.0 / 3.0}, {1e-300, 2e300, -0.0}};
  const Json value = twist_sample_to_json(std::string(63, 'b'), sample);
  const BodyTwistSample back = twist_sample_from_json(Json::parse(value.dump()));
  EXPECT_EQ(back.body, std::string(63, 'b'));
  EXPECT_EQ(back.sample.stamp_ns, sample.stamp_ns);
  EXPECT_EQ(back.sample.seq, sample.seq);
  EXPECT_EQ(back.sample.frame, Frame::Body);
  EXPECT_EQ(back.sample.twist.primal, sample.twist.primal);
  EXPECT_EQ(back.sample.twist.dual, sample.twist.dual);
}

TEST(TwistCodec, RejectsNonFiniteTwists) {
  Json value = twist_sample_to_json("a", TwistSample{});
  value["twist"]["primal"][2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(twist_sample_from_json(value), InputError);
  value["twist"]["primal"][2] = std::numeric_limits<double>::quiet_NaN();
  try {
    twist_sample_from_json(value);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "twist.primal[2]: not a finite number");
  }
}

TEST(TwistCodec, TheContractExample) {
  const auto s = twist_sample_from_json(Json::parse(
      R"({"body":"arm","stamp_ns":1000000,"seq":1,"frame":"space","twist":{"primal":[0,0,1],"dual":[1,0,0]}})"));
  EXPECT_EQ(s.body, "arm");
  EXPECT_EQ(s.sample.stamp_ns, 1000000);
  EXPECT_EQ(s.sample.seq, 1u);
  EXPECT_EQ(s.sample.frame, Frame::Space);
  EXPECT_EQ(s.sample.twist.primal, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(twist_sample_to_json(s.body, s.sample).dump(),
            R"({"body":"arm","stamp_ns":1000000,"seq":1,"frame":"space",)"
            R"("twist":{"primal":[0.0,0.0,1.0],"dual":[1.0,0.0,0.0]}})");
}

struct BadTwist {
  const char* json;
  const char* message;
};
class TwistCodecRejects : public ::testing::TestWithParam<BadTwist> {};

TEST_P(TwistCodecRejects, WithAMessageNamingTheField) {
  try {
    twist_sample_from_json(Json::parse(GetParam().json));
    FAIL() << "accepted " << GetParam().json;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos)
        << "message: " << e.what() << "\nwanted: " << GetParam().message;
  }
}

#define TW R"("twist":{"primal":[0,0,1],"dual":[1,0,0]})"
INSTANTIATE_TEST_SUITE_P(
    All, TwistCodecRejects,
    ::testing::Values(
        BadTwist{R"({"stamp_ns":1,"seq":1,"frame":"space",)" TW "}", "missing field \"body\""},
        BadTwist{R"({"body":7,"stamp_ns":1,"seq":1,"frame":"space",)" TW "}", "body: expected a string, got number"},
        BadTwist{R"({"body":"0123456789012345678901234567890123456789012345678901234567890123",)"
                 R"("stamp_ns":1,"seq":1,"frame":"space",)" TW "}",
                 "body: longer than 63 bytes (64)"},
        BadTwist{R"({"body":"a","stamp_ns":1.5,"seq":1,"frame":"space",)" TW "}", "stamp_ns: expected an integer"},
        BadTwist{R"({"body":"a","stamp_ns":9223372036854775808,"seq":1,"frame":"space",)" TW "}",
                 "stamp_ns: expected an integer"},
        BadTwist{R"({"body":"a","stamp_ns":"1","seq":1,"frame":"space",)" TW "}", "stamp_ns: expected a number"},
        BadTwist{R"({"body":"a","stamp_ns":1,"seq":-1,"frame":"space",)" TW "}", "seq: expected an integer >= 0"},
        BadTwist{R"({"body":"a","stamp_ns":1,"seq":1,"frame":"world",)" TW "}",
                 "frame: expected \"space\" or \"body\", got \"world\""},
        BadTwist{R"({"body":"a","stamp_ns":1,"seq":1,"frame":"space"})", "missing field \"twist\""},
        BadTwist{R"({"body":"a","stamp_ns":1,"seq":1,"frame":"space","twist":{"primal":[0,0],"dual":[1,0,0]}})",
                 "twist.primal: expected an array of 3 numbers"},
        BadTwist{R"({"body":"a","stamp_ns":1,"seq":1,"frame":"space","hold":"linear",)" TW "}",
                 "unknown field \"hold\""}));

}  // namespace
}  // namespace dualpose::json
