#pragma once
/// @file dualpose.hpp
/// The whole kinematics core: header-only, Eigen only, no I/O, no allocation in a step.
#include "dualpose/cayley.hpp"
#include "dualpose/cayley_order.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/exponential.hpp"
#include "dualpose/integrator.hpp"
#include "dualpose/integrator_steps.hpp"
#include "dualpose/point_velocities.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/screw.hpp"
#include "dualpose/tangent.hpp"
#include "dualpose/twist_hold.hpp"
