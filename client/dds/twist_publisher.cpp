#include "dds/twist_publisher.hpp"

#include "dds/convert.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

TwistPublisher::TwistPublisher(const Participant& participant, const TwistPublisherOptions& options)
    : writer_(participant, options.names.twist(), twist_qos(options.depth, options.durability)) {}

void TwistPublisher::publish(std::string_view body, const TwistSample& sample) {
  dualpose_msg_Twist msg{};
  if (!set_key(msg.body, body))
    throw std::invalid_argument("body name longer than " + std::to_string(wire::kMaxNameBytes) +
                                " bytes: " + std::string(body.substr(0, 80)));
  to_wire(sample, msg);
  writer_.write_or_throw(msg);
}

}  // namespace dualpose::dds
