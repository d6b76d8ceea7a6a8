// Must NOT compile (ctest session.refuses_unsupervised_hardware): a ControlLoop
// on the S7 transport without a safety supervisor. With -DRLC_SUPERVISED it
// must compile (the same loop with LoopSafetySupervisor): the check is the
// static_assert, not a typo in this file.
#include <rlc/cable/bounded_tension_solver.hpp>
#include <rlc/control/control.hpp>
#include <rlc/loop/control_loop.hpp>
#include <rlc/safety/loop_supervisor.hpp>
#include <rlc/trajectory/trajectory.hpp>
#include <rlc/transport/s7/s7_transport.hpp>

using Gait = decltype(rlc::presets::paper_gait<double>());
using Controller = rlc::RepetitiveLearningController<double, 2, Gait>;
#ifdef RLC_SUPERVISED
using Supervisor = rlc::LoopSafetySupervisor<double>;
#else
using Supervisor = rlc::SimulationOnlyNoSupervisor;
#endif
template class rlc::ControlLoop<Controller, rlc::BoundedTensionSolver<double>, rlc::S7Transport,
                                Supervisor>;
