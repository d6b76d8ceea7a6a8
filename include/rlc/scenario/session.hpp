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

}  // namespace rlc
