// The default scenario wired through the stub PLC: 70 kg / 1.75 m leg,
// paper gait, default step disturbance, tuned RLC preset, bounded tension
// solver [10, 400] N, SimulatedPlc at 1 kHz, ControlLoop.
#pragma once

#include <rlc/cable/cable.hpp>
#include <rlc/control/control.hpp>
#include <rlc/loop/loop.hpp>
#include <rlc/model/model.hpp>
#include <rlc/trajectory/trajectory.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include <memory>

namespace rlc::test {

template <typename S, typename Supervisor = SimulationOnlyNoSupervisor>
struct LoopScenario {
  using Gait = decltype(presets::paper_gait<S>());
  using Controller = RepetitiveLearningController<S, 2, Gait>;
  using Solver = BoundedTensionSolver<S>;
  using Plc = SimulatedPlc<S>;
  using Loop = ControlLoop<Controller, Solver, Plc, Supervisor>;

  static SimulatedPlcConfig<S> plc_config(const Gait& gait) {
    SimulatedPlcConfig<S> c;
    c.omega_rad_s = gait.omega_rad_s();
    const auto start = gait.at_phase(S(0), S(1));
    c.initial_position_rad = start.position;
    c.initial_velocity_rad_s = start.velocity;
    return c;
  }

  explicit LoopScenario(SimulatedPlcConfig<S> (*tweak)(SimulatedPlcConfig<S>) = nullptr,
                        Supervisor supervisor = Supervisor{})
      : gait(presets::paper_gait<S>()),
        leg(LegParameters<S>::default_scenario()),
        geometry(winter_rope_geometry(leg)),
        controller(gait, presets::tuned_default<S>()),
        plc(tweak ? tweak(plc_config(gait)) : plc_config(gait)),
        loop(std::make_unique<Loop>(controller, solver, plc, geometry, ControlLoopConfig<S>{},
                                    std::move(supervisor))) {}

  Gait gait;
  LegParameters<S> leg;
  RopeGeometry<S, 6> geometry;
  Controller controller;
  Solver solver{};
  Plc plc;
  std::unique_ptr<Loop> loop;
};

}  // namespace rlc::test
