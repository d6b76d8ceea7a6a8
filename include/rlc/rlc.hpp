// rlc — repetitive learning control for rope-driven lower-limb rehabilitation
// robots (Wang, Li & Zhang, Actuators 2023). Umbrella header: includes every
// component but the optional ones with dependencies beyond Eigen
// (rlc/scenario/toml.hpp: toml++; rlc/mujoco/mujoco.hpp: MuJoCo). Each
// component also has its own header, e.g. rlc/basis/basis.hpp.
#pragma once

#include "rlc/basis/basis.hpp"
#include "rlc/cable/cable.hpp"
#include "rlc/control/control.hpp"
#include "rlc/learning/learning.hpp"
#include "rlc/loop/loop.hpp"
#include "rlc/model/model.hpp"
#include "rlc/runtime/fixed_rate_runner.hpp"
#include "rlc/safety/safety.hpp"
#include "rlc/sim/sim.hpp"
#include "rlc/trajectory/trajectory.hpp"
#include "rlc/transport/transport.hpp"
