// Component header: ropes of one leg — geometry, the structure matrix A′
// (paper eqs. 20–21) and tension distribution (eq. 22, the bounded QP and Pott's closed form).
#pragma once

#include "rlc/cable/bounded_tension_solver.hpp"
#include "rlc/cable/closed_form_tension_solver.hpp"
#include "rlc/cable/feasibility.hpp"
#include "rlc/cable/pseudo_inverse_solver.hpp"
#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/cable/torque_polygon.hpp"
