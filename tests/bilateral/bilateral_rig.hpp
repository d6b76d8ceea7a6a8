// Both legs on the stand-in PLC: a BilateralControlLoop with one controller,
// solver, rope geometry and (optionally) safety supervisor per leg, over a
// BilateralSimulatedPlc whose two plants start on their own legs' gait.
#pragma once

#include <rlc/cable/cable.hpp>
#include <rlc/control/control.hpp>
#include <rlc/loop/loop.hpp>
#include <rlc/model/model.hpp>
#include <rlc/safety/loop_supervisor.hpp>
#include <rlc/scenario/scenario.hpp>
#include <rlc/trajectory/trajectory.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include <array>
#include <memory>

namespace rlc::test {

using Gait = decltype(presets::paper_gait<double>());
using Rlc = RepetitiveLearningController<double, 2, Gait>;
using Pd = PdController<double, 2, Gait>;
using Solver = BoundedTensionSolver<double>;
using TwoLegPlc = BilateralSimulatedPlc<double>;

inline Rlc make_controller(const Gait& g, Rlc*) {
  return Rlc(g, presets::tuned_default<double>());
}
inline Pd make_controller(const Gait& g, Pd*) {
  return Pd(g, pd_gains_matching(presets::tuned_default<double>()));
}

/// Per-leg patient of a rig: the leg and the scale of D(φ) on it.
struct RigLeg {
  LegParameters<double> leg{LegParameters<double>::default_scenario()};
  double disturbance_scale{1};
};

template <typename Controller, typename Supervisor = SimulationOnlyNoSupervisor>
struct BilateralRig {
  using Loop = BilateralControlLoop<Controller, Solver, TwoLegPlc, Supervisor>;

  static SimulatedPlcConfig<double> plc_config(const Gait& g, const RigLeg& l, double phase) {
    SimulatedPlcConfig<double> c;
    c.leg = l.leg;
    c.geometry = winter_rope_geometry(l.leg);
    c.omega_rad_s = g.omega_rad_s();
    c.start_phase = phase;
    const auto start = g.at_phase(phase, 1.0);
    c.initial_position_rad = start.position;
    c.initial_velocity_rad_s = start.velocity;
    return c;
  }
  static std::array<Supervisor, 2> supervisors(const Gait& g) {
    if constexpr (std::is_same_v<Supervisor, SimulationOnlyNoSupervisor>) {
      return {};
    } else {
      const auto cfg = Scenario::builtin_default().supervisor_config();
      return {Supervisor(g, cfg), Supervisor(g, cfg)};
    }
  }

  explicit BilateralRig(RigLeg left = {}, RigLeg right = {}, double offset = 0.5)
      : gait(presets::paper_gait<double>()),
        legs{left, right},
        geometry{winter_rope_geometry(left.leg), winter_rope_geometry(right.leg)},
        left_controller(make_controller(gait, static_cast<Controller*>(nullptr))),
        right_controller(make_controller(gait, static_cast<Controller*>(nullptr))),
        plc({plc_config(gait, left, 0.0), plc_config(gait, right, offset)}, {}) {
    plc.leg(kLeftLeg).set_disturbance_scale(left.disturbance_scale);
    plc.leg(kRightLeg).set_disturbance_scale(right.disturbance_scale);
    ControlLoopConfig<double> cfg;
    cfg.right_phase_offset = offset;
    loop = std::make_unique<Loop>(typename Loop::Controllers{left_controller, right_controller},
                                  typename Loop::Solvers{left_solver, right_solver}, plc, geometry,
                                  cfg, supervisors(gait));
  }

  Gait gait;
  std::array<RigLeg, 2> legs;
  std::array<RopeGeometry<double, 6>, 2> geometry;
  Controller left_controller;
  Controller right_controller;
  Solver left_solver{};
  Solver right_solver{};
  TwoLegPlc plc;
  std::unique_ptr<Loop> loop;
};

/// Hemiparetic default of the tests and the example: the left leg affected,
/// its periodic disturbance 3× the right leg's, and a lighter, shorter patient
/// side for asymmetric geometry (1.70 m / 65 kg segments on the left).
inline std::array<RigLeg, 2> hemiparetic_legs() {
  RigLeg left{LegParameters<double>::from_anthropometry(1.70, 65.0), 3.0};
  RigLeg right{LegParameters<double>::default_scenario(), 1.0};
  return {left, right};
}

}  // namespace rlc::test
