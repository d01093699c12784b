#include "dds/entity.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

dds_return_t check(dds_return_t rc, const char* what) {
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
    throw std::runtime_error(std::string(what) +
                             ": not allowed by DDS Security (the permissions document of this identity does not grant "
                             "it; docs/deployment.md §Security)");
  if (rc < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
  return rc;
}

Participant::Participant(dds_domainid_t domain, const dds_qos_t* qos)
    : entity_(dds_create_participant(domain, qos, nullptr), "dds_create_participant") {}

Listener::Listener(void* arg) : listener_(dds_create_listener(arg)) {
  if (listener_ == nullptr) throw std::runtime_error("dds_create_listener: out of memory");
}

Listener::~Listener() { dds_delete_listener(listener_); }

}  // namespace dualpose::dds
