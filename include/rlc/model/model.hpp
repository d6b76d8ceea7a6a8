// Component header: the planar 2-DOF leg of paper eq. (3), its parameters
// (Winter's anthropometry), disturbance models D(φ) and measurement noise.
#pragma once

#include "rlc/model/disturbance.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/model/leg_parameters.hpp"
#include "rlc/model/measurement_noise.hpp"
