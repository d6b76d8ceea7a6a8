// Component header: gait trajectories (paper eqs. 1–2) and the phase clock.
#pragma once

#include "rlc/trajectory/fit.hpp"
#include "rlc/trajectory/fourier_series.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/trajectory/presets.hpp"
#include "rlc/trajectory/range_of_motion.hpp"
#include "rlc/trajectory/speed_ramp.hpp"
