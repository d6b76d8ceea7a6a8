// Fixture for structure.detects_backward_include: loop must not include safety.
#pragma once

#include "rlc/safety/supervisor.hpp"
