#include "dds/twist_publisher.hpp"

#include "dds/convert.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

TwistPublisher::TwistPublisher(const Participant& participant, const TwistPublisherOptions& options)
    : writer_(participant, options.names.twist(), twist_qos(options.depth, options.durability)) {}

namespace {
dualpose_msg_Twist keyed(std::string_view body) {
  dualpose_msg_Twist msg{};
  if (!set_key(msg.body, body))
    throw std::invalid_argument("body name longer than " + std::to_string(wire::kMaxNameBytes) +
                                " bytes: " + std::string(body.substr(0, 80)));
  return msg;
}
}  // namespace

void TwistPublisher::publish(std::string_view body, const TwistSample& sample) {
  dualpose_msg_Twist msg = keyed(body);
  to_wire(sample, msg);
  writer_.write_or_throw(msg);
}

void TwistPublisher::unregister(std::string_view body) {
  const dualpose_msg_Twist msg = keyed(body);
  check(dds_unregister_instance(writer_.handle(), &msg), "dds_unregister_instance");
}

}  // namespace dualpose::dds
