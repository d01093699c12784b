#include "dds/twist_publisher.hpp"

#include "dds/convert.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

TwistPublisher::TwistPublisher(const Participant& participant, const TwistPublisherOptions& options)
    : writer_(participant, options.names.twist(), twist_qos(options.depth, options.durability, options.history)) {}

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
  if (!try_publish(body, sample))
    throw std::runtime_error(
        "dds_write: timed out (the writer's history is full of samples a reader has not "
        "acknowledged)");
}

bool TwistPublisher::try_publish(std::string_view body, const TwistSample& sample) {
  dualpose_msg_Twist msg = keyed(body);
  to_wire(sample, msg);
  const dds_return_t rc = writer_.write(msg);
  if (rc == DDS_RETCODE_TIMEOUT) return false;
  check(rc, "dds_write");
  return true;
}

void TwistPublisher::unregister(std::string_view body) {
  const dualpose_msg_Twist msg = keyed(body);
  check(dds_unregister_instance(writer_.handle(), &msg), "dds_unregister_instance");
}

}  // namespace dualpose::dds
