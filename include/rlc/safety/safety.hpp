// Component header: safety supervisor, soft start/stop, fixed-rate loop
// runner, rate-limited speed changes and learned-profile files (issue 7).
#pragma once

#include "rlc/safety/crc32.hpp"
#include "rlc/safety/fault.hpp"
#include "rlc/safety/fixed_rate_runner.hpp"
#include "rlc/safety/learned_profile.hpp"
#include "rlc/safety/loop_supervisor.hpp"
#include "rlc/safety/safety_supervisor.hpp"
#include "rlc/safety/soft_start.hpp"
#include "rlc/safety/speed_ramp.hpp"
#include "rlc/safety/supervisor_config.hpp"
