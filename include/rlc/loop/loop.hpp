// Loop component: ControlLoop (feedback → controller → bounded tensions →
// command, one step() per control period), the supervisor hook it calls, and
// timing statistics. The fixed-rate runner lives in rlc/runtime/
#pragma once

#include "rlc/loop/control_loop.hpp"
#include "rlc/loop/loop_statistics.hpp"
#include "rlc/loop/soft_start.hpp"
#include "rlc/loop/supervisor_hook.hpp"
