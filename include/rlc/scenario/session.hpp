// A TherapySession from a Scenario: the gait, the controller controller.type
// names (scenario/controllers.hpp), the bounded tension solver on
// [ropes] tension bounds and T_ref, the rope geometry, the [loop] settings and
// the supervisor configured from [safety] (its period simulation.dt_s, its
// tension bounds those of [ropes]: one home per setting). Plus the in-process
// stub PLC of the same scenario, for simulations and tests.
#pragma once

#include "rlc/cable/bounded_tension_solver.hpp"
#include "rlc/scenario/controllers.hpp"
#include "rlc/scenario/scenario.hpp"
#include "rlc/session/therapy_session.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"

#include <array>
#include <optional>
#include <utility>

namespace rlc {

/// The gait type of every scenario.
using ScenarioGait = decltype(std::declval<const Scenario&>().joint_trajectory());

/// SimulatedPlc settings of the scenario: its leg, ropes, period, gait ω and
/// speed, tension bounds, noise. The leg starts at `initial_position_rad`
/// (default: the gait's posture at phase 0) with `initial_velocity_rad_s`
/// (default: 0, a leg at rest before the session starts).
inline SimulatedPlcConfig<double> simulated_plc_config(
    const Scenario& sc, std::optional<JointVector<double>> initial_position_rad = std::nullopt,
    JointVector<double> initial_velocity_rad_s = JointVector<double>::Zero()) {
  const auto gait = sc.joint_trajectory();
  SimulatedPlcConfig<double> c;
  c.leg = sc.leg_parameters();
  c.geometry = sc.rope_geometry();
  c.period_s = sc.simulation.dt_s;
  c.omega_rad_s = gait.omega_rad_s();
  c.speed_factor = sc.trajectory.speed_factor;
  c.preload_n = sc.tension_limits().min_n.minCoeff();
  c.max_tension_n = sc.tension_limits().max_n.maxCoeff();
  c.initial_position_rad =
      initial_position_rad
          ? *initial_position_rad
          : JointVector<double>(gait.at_phase(0.0, sc.trajectory.speed_factor).position);
  c.initial_velocity_rad_s = initial_velocity_rad_s;
  c.noise = sc.disturbance.noise;
  return c;
}

/// The legs of a bilateral scenario's stand-in PLC: leg i is that side's
/// leg_scenario() (its segments, ropes, bounds), at rest at posture[i]
/// (default: the gait's posture at the leg's phase, the right leg at
/// bilateral.right_phase_offset). Its disturbance scale
/// (Scenario::disturbance_scale) is set on the PLC built from them.
inline std::array<SimulatedPlcConfig<double>, kMaxLegs> bilateral_simulated_plc_configs(
    const Scenario& sc,
    std::optional<std::array<JointVector<double>, kMaxLegs>> posture = std::nullopt) {
  const auto gait = sc.joint_trajectory();
  std::array<SimulatedPlcConfig<double>, kMaxLegs> c;
  for (int i = 0; i < kMaxLegs; ++i) {
    const LegSide side = static_cast<LegSide>(i);
    const double phase = side == LegSide::kRight ? sc.bilateral.right_phase_offset : 0.0;
    auto& leg = c[std::size_t(i)];
    leg = simulated_plc_config(
        sc.leg_scenario(side),
        posture ? (*posture)[std::size_t(i)]
                : JointVector<double>(gait.at_phase(phase, sc.trajectory.speed_factor).position));
    leg.start_phase = phase;
  }
  return c;
}

/// The two-leg stand-in PLC of a bilateral scenario (bilateral_simulated_plc_configs).
inline BilateralSimulatedPlc<double, ScenarioDisturbance> bilateral_simulated_plc(
    const Scenario& sc,
    std::optional<std::array<JointVector<double>, kMaxLegs>> posture = std::nullopt) {
  BilateralSimulatedPlc<double, ScenarioDisturbance> plc(
      bilateral_simulated_plc_configs(sc, posture),
      {sc.disturbance_model(), sc.disturbance_model()});
  for (int i = 0; i < kMaxLegs; ++i)
    plc.leg(i).set_disturbance_scale(sc.disturbance_scale(static_cast<LegSide>(i)));
  return plc;
}

/// Builds the session the scenario describes on `transport` and returns
/// f(session) (the session lives only during the call: it is not movable).
/// `config`: usually sc.session_config() (the [session] table) with the run's
/// profile and log files set.
/// The session talks to `transport` through the scenario's state predictor
/// (loop.prediction_horizon_s; 0 passes every block as read).
/// Throws ConfigError / ProfileError / SessionLogError as TherapySession does.
template <typename Transport, typename F>
auto with_session(const Scenario& sc, Transport& transport, const SessionConfig& config, F&& f) {
  sc.validate();
  const auto gait = sc.joint_trajectory();
  using Trajectory = SoftStartTrajectory<double, 2, ScenarioGait>;
  const BoundedTensionSolver<double> solver(sc.tension_limits());
  const auto geometry = sc.rope_geometry();
  const auto loop_config = sc.control_loop_config();
  const auto supervisor_config = sc.supervisor_config();
  PredictingTransport<Transport> link(transport, sc.predictor_config());
  return with_controller_entry(sc, [&](const auto& entry) {
    using Controller = decltype(entry.make(sc, std::declval<const Trajectory&>()));
    TherapySession<ScenarioGait, Controller, BoundedTensionSolver<double>,
                   PredictingTransport<Transport>>
        session(
            gait, [&](const Trajectory& t) { return entry.make(sc, t); }, solver, link, geometry,
            loop_config, supervisor_config, config);
    return f(session);
  });
}

/// The two-leg session a bilateral scenario describes ([patient.left] and
/// [patient.right]) on `transport`, and f(session): each leg its own
/// controller, solver, rope geometry and supervisor from its leg_scenario(),
/// one gait clock with the right leg at bilateral.right_phase_offset. The
/// state predictor (loop.prediction_horizon_s > 0) models one leg: a
/// bilateral session refuses it (ConfigError) rather than predict one leg only.
template <typename Transport, typename F>
auto with_bilateral_session(const Scenario& sc, Transport& transport, const SessionConfig& config,
                            F&& f) {
  sc.validate();
  const std::array<Scenario, 2> leg{sc.leg_scenario(LegSide::kLeft),
                                    sc.leg_scenario(LegSide::kRight)};
  if (sc.loop.prediction_horizon_s != 0.0)
    detail::throw_config_error("loop.prediction_horizon_s", sc.loop.prediction_horizon_s,
                               "the state predictor models one leg: a bilateral session needs 0");
  const auto gait = sc.joint_trajectory();
  using Trajectory = SoftStartTrajectory<double, 2, ScenarioGait>;
  using Solver = BoundedTensionSolver<double>;
  const std::array<Solver, 2> solvers{Solver(leg[0].tension_limits()),
                                      Solver(leg[1].tension_limits())};
  auto loop_config = sc.control_loop_config();
  loop_config.right_phase_offset = sc.bilateral.right_phase_offset;
  return with_controller_entry(sc, [&](const auto& entry) {
    using Controller = decltype(entry.make(sc, std::declval<const Trajectory&>()));
    BilateralTherapySession<ScenarioGait, Controller, Solver, Transport> session(
        gait,
        [&](const Trajectory& t, LegSide side) { return entry.make(leg[leg_index(side)], t); },
        solvers, transport, {leg[0].rope_geometry(), leg[1].rope_geometry()}, loop_config,
        {leg[0].supervisor_config(), leg[1].supervisor_config()}, config);
    return f(session);
  });
}

}  // namespace rlc
