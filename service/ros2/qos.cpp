#include "ros2/qos.hpp"

namespace dualpose::service::ros2 {

dds::Qos default_qos(std::int32_t depth) {
  dds::Qos q;
  q.reliable().keep_last(depth).durability(dds::Durability::Volatile).autodispose(false).xcdr1();
  return q;
}

}  // namespace dualpose::service::ros2
