// Closed loop on the MuJoCo plant, the counterpart of rlc::simulate (sim/):
// once per control period dt
//   1. the controller sees the MuJoCo state θ, θ̇ and returns τ (eq. 19);
//   2. the tension solver distributes τ on rlc's A′(θ) at that posture (eq. 22
//      or the bounded solver of docs/design.md §4);
//   3. the tensions become the drives' controls (MuJoCo applies −ten_Jᵀ T along
//      the tendons, re-evaluated at every RK4 stage: the tension, not the
//      torque, is held over the period), and −E(θ) − V(θ̇) − D(φ) (eq. 3) is
//      applied as qfrc_applied, held over the period (E, V from the period
//      start, D at the middle of the period);
//   4. mj_step with the model's integrator (RK4) and timestep dt.
// The loop itself is rlc::simulate's (detail::run_closed_loop); metrics and the
// observer are as there, plus tension diagnostics.
#pragma once

#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/mujoco/plant.hpp"
#include "rlc/sim/closed_loop.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace rlc {

template <int Ropes = 6>
struct MujocoSimulationResult : SimulationResult<double> {
  std::int64_t inexact_tension_periods{0};  ///< solver status not kOk/kAtBound
  double max_torque_residual_nm{0};         ///< max ‖A′T − τ‖ over the run
  int mujoco_warnings{0};                   ///< MuJoCo warnings raised during the run
};

/// One control period as the observer sees it.
template <int Ropes = 6>
struct MujocoSimulationSample : SimulationSample<double> {
  Eigen::Matrix<double, Ropes, 1> tensions_n;
  Eigen::Vector2d achieved_torque_nm;  ///< A′T at the period start
  TensionStatus tension_status{TensionStatus::kOk};
};

/// Runs `controller` on the MuJoCo plant (with ropes) for settings.cycles gait
/// cycles, starting on the desired trajectory at φ = 0 with its velocity;
/// `solver.solve(A′, τ)` turns torques into tensions, `disturbance(phase)` is
/// D of eq. (3) [hip, knee], N·m. Sets the plant's timestep to settings.dt_s
/// and its time to 0. Throws ConfigError for bad settings or a plant without
/// ropes; the loop itself does not allocate.
template <int Ropes, class Controller, class Trajectory, class Disturbance, class Solver,
          class Observer = NoObserver>
MujocoSimulationResult<Ropes> simulate_on_mujoco(
    MujocoLegPlant<Ropes>& plant, Controller& controller, const Trajectory& trajectory,
    const Disturbance& disturbance, const Solver& solver,
    const SimulationSettings<double>& settings, Observer&& observer = Observer{}) {
  using Vector2 = Eigen::Vector2d;
  detail::check_simulation_settings(settings);
  if (!plant.has_ropes())
    detail::throw_config_error("simulate_on_mujoco.plant", "no ropes",
                               "the MuJoCo plant needs its ropes");
  if (plant.set_timestep(settings.dt_s) != MujocoStatus::kOk)
    detail::throw_config_error("simulation.dt_s", settings.dt_s, "refused by MuJoCo");
  GaitPhaseClock<double> clock(trajectory.omega_rad_s(), settings.speed_factor,
                               settings.speed_factor > 2.0 ? settings.speed_factor : 2.0);
  const auto start = trajectory.at_phase(0.0, settings.speed_factor);
  if (plant.set_state(start.position, start.velocity) != MujocoStatus::kOk)
    detail::throw_config_error("simulate_on_mujoco.trajectory", "start",
                               "not a finite state at phase 0");
  plant.data()->time = 0;
  const int warnings_at_start = plant.warnings();
  const LegModel<double>& leg = plant.leg();

  MujocoSimulationResult<Ropes> result;
  const double dt = settings.dt_s;
  detail::run_closed_loop(
      plant, clock, controller, trajectory, settings, nullptr, result,
      [&](const SimulationSample<double>& period, const auto&) {
        const Vector2& q = period.position_rad;
        const auto tension = solver.solve(structure_matrix(plant.ropes(), q), period.torque_nm);
        if (!exact(tension.status)) ++result.inexact_tension_periods;
        if (tension.residual_nm > result.max_torque_residual_nm)
          result.max_torque_residual_nm = tension.residual_nm;

        MujocoSimulationSample<Ropes> sample;
        static_cast<SimulationSample<double>&>(sample) = period;
        sample.tensions_n = tension.tensions_n;
        sample.achieved_torque_nm = tension.achieved_torque_nm;
        sample.tension_status = tension.status;
        observer(sample);

        const Vector2 passive = leg.elastic(q) + leg.viscous(period.velocity_rad_s) +
                                disturbance(period.phase + 0.5 * dt * clock.phase_rate_hz());
        const MujocoStatus stepped = plant.step(tension.tensions_n, -passive);
        const bool clock_ok = clock.advance(dt) == ClockStatus::kOk;
        // MuJoCo resets the state after a bad acceleration and warns: stop then too.
        return detail::PeriodStep{clock_ok, stepped == MujocoStatus::kOk &&
                                                plant.position_rad().allFinite() &&
                                                plant.velocity_rad_s().allFinite()};
      });
  result.mujoco_warnings = plant.warnings() - warnings_at_start;
  return result;
}

}  // namespace rlc
