// Component header: joint-space controllers — RLC (eq. 19) and the PD baseline,
// tracking errors (eqs. 4–7), gains and presets.
#pragma once

#include "rlc/control/gains.hpp"
#include "rlc/control/pd_controller.hpp"
#include "rlc/control/presets.hpp"
#include "rlc/control/rlc_controller.hpp"
#include "rlc/control/tracking_errors.hpp"
#include "rlc/control/types.hpp"
