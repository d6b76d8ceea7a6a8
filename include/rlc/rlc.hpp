// rlc — repetitive learning control for rope-driven lower-limb rehabilitation
// robots (Wang, Li & Zhang, Actuators 2023). Umbrella header of the math core
// (CMake rlc::rlc: Eigen only, no sockets, no threads): every component but
// the optional ones — the S7 link and the fixed-rate runner (rlc::s7:
// rlc/transport/s7/s7.hpp, rlc/runtime/fixed_rate_runner.hpp), TOML scenarios
// (rlc::scenario: rlc/scenario/toml.hpp) and MuJoCo (rlc::mujoco:
// rlc/mujoco/mujoco.hpp). Each component also has its own header, e.g.
// rlc/basis/basis.hpp.
#pragma once

#include "rlc/basis/basis.hpp"
#include "rlc/cable/cable.hpp"
#include "rlc/control/control.hpp"
#include "rlc/learning/learning.hpp"
#include "rlc/loop/loop.hpp"
#include "rlc/model/model.hpp"
#include "rlc/reference/reference.hpp"
#include "rlc/safety/safety.hpp"
#include "rlc/sim/sim.hpp"
#include "rlc/trajectory/trajectory.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/transport.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"
