// Component header: joint-space controllers — RLC (eq. 19), the PD baseline and
// the computed-torque comparison, the JointController seam, tracking errors
// (eqs. 4–7), gains and presets.
#pragma once

#include "rlc/control/computed_torque_controller.hpp"
#include "rlc/control/controller_common.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/joint_controller.hpp"
#include "rlc/control/pd_controller.hpp"
#include "rlc/control/presets.hpp"
#include "rlc/control/rlc_controller.hpp"
#include "rlc/control/tracking_errors.hpp"
#include "rlc/control/types.hpp"
