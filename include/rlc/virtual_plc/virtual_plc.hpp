// The PLC side, for simulation and tests: the C++ twin of the PLC program
// (plc/) and the CPU that scans it, the virtual S7-1200 in simulated time with
// its link model, and the stand-in PLCs of one leg and of both legs.
#pragma once

#include "rlc/virtual_plc/link_timing.hpp"
#include "rlc/virtual_plc/plc_program.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"
#include "rlc/virtual_plc/virtual_cpu.hpp"
#include "rlc/virtual_plc/virtual_s7_1200.hpp"
