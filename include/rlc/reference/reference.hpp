// Reference component: the soft start / soft stop blend from the resting
// posture onto the gait and back (GaitTransition, SoftStartTrajectory).
#pragma once

#include "rlc/reference/soft_start.hpp"
