// Component header: learning laws — the periodic-disturbance learner (eq. 18)
// and the impedance-bound law (eq. 12).
#pragma once

#include "rlc/learning/impedance_bound_law.hpp"
#include "rlc/learning/learned_profile.hpp"
#include "rlc/learning/periodic_disturbance_learner.hpp"
#include "rlc/learning/schedules.hpp"
#include "rlc/learning/status.hpp"
