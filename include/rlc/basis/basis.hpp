// Component header: periodic shape functions (paper eqs. 15–17).
#pragma once

#include "rlc/basis/periodic_hat_basis.hpp"
