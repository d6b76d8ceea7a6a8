// Loop component: ControlLoop (feedback → controller → bounded tensions →
// command, one step() per control period, for one leg or both on one block),
// the per-leg LegChannel, the supervisor hook it calls and the gait clock.
// The fixed-rate runner lives in rlc/runtime/
#pragma once

#include "rlc/loop/control_loop.hpp"
#include "rlc/loop/leg_channel.hpp"
#include "rlc/loop/loop_clock.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/loop/supervisor_hook.hpp"
