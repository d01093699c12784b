#pragma once
#include "config/config.hpp"

namespace dualpose::service {

/// Runs dualposed until SIGINT or SIGTERM; returns the exit status (0 after a clean shutdown).
/// Setup errors throw.
int run(const ServiceConfig& config);

}  // namespace dualpose::service
