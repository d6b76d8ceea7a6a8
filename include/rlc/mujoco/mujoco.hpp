// Component header (optional, needs MuJoCo ≥ 2.2, <mujoco/mujoco.h>): MJCF
// model of the leg and its ropes, the leg as a MuJoCo plant, and the closed
// loop controller → tension solver → MuJoCo. Not included by rlc/rlc.hpp.
#pragma once

#include "rlc/mujoco/closed_loop.hpp"
#include "rlc/mujoco/mjcf.hpp"
#include "rlc/mujoco/plant.hpp"
