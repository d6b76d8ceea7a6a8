// Component header: RK4 integration and the closed-loop leg simulation.
#pragma once

#include "rlc/sim/closed_loop.hpp"
#include "rlc/sim/rk4.hpp"
