// Closed-loop simulation of a joint-space controller on the 2-DOF leg
// (docs/design.md §5): the controller runs once per period dt, its torque is held
// over the period, the plant M θ̈ + C θ̇ + G + E + V + D(φ) = τ (eq. 3) is
// integrated by fixed-step RK4, and per-gait-cycle metrics are collected.
// Allocation happens only when the result is set up; the loop itself does not
// allocate, so a 20-cycle run costs ~60 000 controller and 240 000 dynamics
// evaluations and nothing else.
#pragma once

#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/model/measurement_noise.hpp"
#include "rlc/sim/leg_plant.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace rlc {

template <typename Scalar>
struct SimulationSettings {
  Scalar dt_s{Scalar(0.001)};  ///< control period = integration step (s)
  int cycles{20};              ///< gait cycles to run
  Scalar speed_factor{1};      ///< gait speed × nominal
};

/// Metrics of one gait cycle, per joint [hip, knee]; errors of the true
/// (noise-free) state against the desired trajectory, sampled once a period.
template <typename Scalar>
struct CycleMetrics {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  Vector2 pos_rms_rad = Vector2::Zero();
  Vector2 vel_rms_rad_s = Vector2::Zero();
  Vector2 pos_max_rad = Vector2::Zero();     ///< max |e_f|
  Vector2 torque_peak_nm = Vector2::Zero();  ///< max |τ|
  int periods{0};
};

/// Accumulates one gait cycle's metrics period by period; finish() turns the
/// sums of squares into RMS values and starts the next cycle's sums.
template <typename Scalar>
class CycleMetricsAccumulator {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;

  /// One period: position error e, velocity error de, torque tau.
  void add(CycleMetrics<Scalar>& m, const Vector2& e, const Vector2& de,
           const Vector2& tau) noexcept {
    pos_sq_ += e.cwiseAbs2();
    vel_sq_ += de.cwiseAbs2();
    m.pos_max_rad = m.pos_max_rad.cwiseMax(e.cwiseAbs());
    m.torque_peak_nm = m.torque_peak_nm.cwiseMax(tau.cwiseAbs());
    ++m.periods;
  }

  void finish(CycleMetrics<Scalar>& m) noexcept {
    m.pos_rms_rad = (pos_sq_ / Scalar(m.periods)).cwiseSqrt();
    m.vel_rms_rad_s = (vel_sq_ / Scalar(m.periods)).cwiseSqrt();
    pos_sq_.setZero();
    vel_sq_.setZero();
  }

 private:
  Vector2 pos_sq_ = Vector2::Zero();
  Vector2 vel_sq_ = Vector2::Zero();
};

/// One control period as the observer sees it.
template <typename Scalar>
struct SimulationSample {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  Scalar time_s{0};
  Scalar phase{0};
  std::int64_t cycle{0};
  Vector2 desired_position_rad, desired_velocity_rad_s;
  Vector2 position_rad, velocity_rad_s;  ///< true state
  Vector2 torque_nm;
  ControlStatus status{ControlStatus::kOk};
};

template <typename Scalar>
struct SimulationResult {
  std::vector<CycleMetrics<Scalar>> cycles;
  std::int64_t periods{0};
  std::int64_t fault_periods{0};      ///< periods whose controller status was a fault
  std::int64_t saturated_periods{0};  ///< periods with a clipped torque
  bool diverged{false};               ///< plant state left the finite numbers: stopped early
};

/// Observer that ignores every sample.
struct NoObserver {
  template <typename Sample>
  void operator()(const Sample&) const noexcept {}
};

namespace detail {
template <typename Scalar>
void check_simulation_settings(const SimulationSettings<Scalar>& settings) {
  require_positive("simulation.dt_s", settings.dt_s);
  if (settings.cycles < 1)
    detail::throw_config_error("simulation.cycles", settings.cycles, "must be >= 1");
}

/// What one period's actuation reports to the loop after stepping the plant.
struct PeriodStep {
  bool clock_ok;      ///< the clock advanced (false only past 2^53 cycles)
  bool plant_finite;  ///< the plant is still in a finite, accepted state
};

/// The closed loop of simulate() and simulate_on_mujoco(), written once. Per
/// period: read the plant (θ, θ̇), let `noise` corrupt what the controller
/// measures, controller.update, metrics of the true state against θ_d, then
/// `actuate(sample, out)` calls the observer, applies the command to the plant
/// over [t, t + dt] and advances `clock` (torque held, or tensions held through
/// the ropes: the plant decides). Stops after settings.cycles gait cycles, at a
/// clock refusal or when the plant leaves the finite numbers (result.diverged).
template <typename Scalar, LegPlant Plant, class Controller, class Trajectory, class Actuate>
void run_closed_loop(Plant& plant, const GaitPhaseClock<Scalar>& clock, Controller& controller,
                     const Trajectory& trajectory, const SimulationSettings<Scalar>& settings,
                     std::type_identity_t<MeasurementNoise<Scalar>>* noise,
                     std::type_identity_t<SimulationResult<Scalar>>& result, Actuate&& actuate) {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  result.cycles.resize(static_cast<std::size_t>(settings.cycles));
  CycleMetricsAccumulator<Scalar> metrics;
  const Scalar dt = settings.dt_s;
  while (clock.cycle() < settings.cycles) {
    const auto c = static_cast<std::size_t>(clock.cycle());
    const Scalar phase = clock.phase();
    const Vector2 q = plant.position_rad(), dq = plant.velocity_rad_s();

    ControlInput<Scalar, 2> in;
    in.phase = phase;
    in.speed_factor = clock.speed_factor();
    in.time_s = clock.elapsed_s();
    in.dt_s = dt;
    if (noise) {
      noise->apply(q, dq, in.position_rad, in.velocity_rad_s);
    } else {
      in.position_rad = q;
      in.velocity_rad_s = dq;
    }
    const auto out = controller.update(in);
    if (is_fault(out.status)) ++result.fault_periods;
    if (out.status == ControlStatus::kSaturated) ++result.saturated_periods;

    const auto desired = trajectory.at_phase(phase, clock.speed_factor());
    const Vector2 e = q - desired.position, de = dq - desired.velocity;
    auto& m = result.cycles[c];
    metrics.add(m, e, de, out.torque_nm);
    const PeriodStep stepped =
        actuate(SimulationSample<Scalar>{clock.elapsed_s(), phase, clock.cycle(), desired.position,
                                         desired.velocity, q, dq, out.torque_nm, out.status},
                out);
    if (!stepped.clock_ok) break;
    ++result.periods;

    if (clock.cycle() != static_cast<std::int64_t>(c)) metrics.finish(m);
    if (!stepped.plant_finite) {
      result.diverged = true;
      break;
    }
  }
}
}  // namespace detail

/// Runs `controller` on `leg` under `disturbance` (a callable phase → torque
/// [hip, knee], N·m) for settings.cycles gait cycles, starting on the desired
/// trajectory at φ = 0 with its velocity. `noise` (optional) corrupts what the
/// controller measures. `observer(sample)` is called once a period.
template <typename Scalar, class Controller, class Trajectory, class Disturbance,
          class Observer = NoObserver>
SimulationResult<Scalar> simulate(const LegModel<Scalar>& leg, Controller& controller,
                                  const Trajectory& trajectory, const Disturbance& disturbance,
                                  const SimulationSettings<Scalar>& settings,
                                  std::type_identity_t<MeasurementNoise<Scalar>>* noise = nullptr,
                                  Observer&& observer = Observer{}) {
  detail::check_simulation_settings(settings);
  RigidLegPlant<Scalar, detail::DisturbanceRef<Disturbance>> plant(
      leg, detail::DisturbanceRef<Disturbance>{&disturbance},
      GaitPhaseClock<Scalar>(
          trajectory.omega_rad_s(), settings.speed_factor,
          settings.speed_factor > Scalar(2) ? settings.speed_factor : Scalar(2)));
  const auto start = trajectory.at_phase(Scalar(0), settings.speed_factor);
  plant.set_state(start.position, start.velocity);

  SimulationResult<Scalar> result;
  // The plant's clock is the true phase, also the controller's; τ is held over
  // the period and the disturbance follows the phase within it.
  detail::run_closed_loop(
      plant, plant.clock(), controller, trajectory, settings, noise, result,
      [&](const SimulationSample<Scalar>& sample, const auto&) {
        observer(sample);
        const bool clock_ok = plant.step_held(sample.torque_nm, settings.dt_s) == ClockStatus::kOk;
        return detail::PeriodStep{clock_ok, plant.state().allFinite()};
      });
  return result;
}

}  // namespace rlc
