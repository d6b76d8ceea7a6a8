// SimulatedLeg: one leg of the stand-in PLC (SimulatedPlc, simulated_plc.hpp)
// — the 2-DOF leg (eq. 3) integrated by RK4 with the rope torque A′(θ)T of the
// tensions its drives apply, its sensors (noise, an injected spike) and its
// six drives (setpoints clamped to [preload_n, max_tension_n], slack ropes).
// SimulatedPlcConfig configures it; the PLC's program around it (mode,
// sequence, faults, watchdog) is SimulatedPlc's.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/disturbance.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/model/measurement_noise.hpp"
#include "rlc/sim/leg_plant.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <string>

namespace rlc {

template <typename Scalar, typename Disturbance, int Legs>
class SimulatedPlc;

/// Default six-rope geometry for a leg given by its parameters: thigh and shank
/// lengths from `leg`, hip height 0.530 H with H = L_thigh / 0.245 (Winter:
/// greater trochanter at 0.530 of body height, thigh 0.245).
template <typename Scalar>
RopeGeometry<Scalar, kRopesPerLeg> winter_rope_geometry(const LegParameters<Scalar>& leg) {
  const Scalar height_m = leg.thigh.length_m / Scalar(LegParameters<Scalar>::Winter::kThighLength);
  return RopeGeometry<Scalar, kRopesPerLeg>::default_for(leg.thigh.length_m, leg.shank.length_m,
                                                         Scalar(0.530) * height_m);
}

template <typename Scalar>
struct SimulatedPlcConfig {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  LegParameters<Scalar> leg{LegParameters<Scalar>::default_scenario()};
  RopeGeometry<Scalar, kRopesPerLeg> geometry{winter_rope_geometry(leg)};
  Scalar period_s{Scalar(0.001)};     ///< plant time per read_feedback (one PLC period)
  int substeps{1};                    ///< RK4 steps per period
  bool structure_per_stage{false};    ///< A′ at every RK4 stage (else held over a step)
  Scalar omega_rad_s{Scalar(2.094)};  ///< nominal gait ω of the disturbance's phase
  Scalar speed_factor{1};
  Scalar start_phase{0};
  Scalar preload_n{Scalar(10)};       ///< idle pretension and lower clamp (N)
  Scalar max_tension_n{Scalar(400)};  ///< drive-unit limit, upper clamp (N)
  Vector2 initial_position_rad{Vector2::Zero()};
  Vector2 initial_velocity_rad_s{Vector2::Zero()};
  typename MeasurementNoise<Scalar>::Parameters noise{};  ///< σ = 0: exact (float32) values

  /// Throws ConfigError naming the field.
  void validate() const {
    leg.validate();
    geometry.validate();
    require_positive("simulated_plc.period_s", period_s);
    if (substeps < 1)
      detail::throw_config_error("simulated_plc.substeps", substeps, "must be >= 1");
    require_positive("simulated_plc.omega_rad_s", omega_rad_s);
    require_in_range("simulated_plc.speed_factor", speed_factor, Scalar(0), Scalar(10));
    require_in_range("simulated_plc.start_phase", start_phase, Scalar(0), Scalar(1));
    require_non_negative("simulated_plc.preload_n", preload_n);
    require_finite("simulated_plc.max_tension_n", max_tension_n);
    if (!(max_tension_n > preload_n))
      detail::throw_config_error("simulated_plc.max_tension_n", max_tension_n,
                                 "must be greater than simulated_plc.preload_n");
    require_each("simulated_plc.initial_position_rad", initial_position_rad,
                 [](const std::string& f, Scalar v) { require_finite(f, v); });
    require_each("simulated_plc.initial_velocity_rad_s", initial_velocity_rad_s,
                 [](const std::string& f, Scalar v) { require_finite(f, v); });
  }
};

/// One leg of the stand-in PLC: its plant (model, disturbance, RK4, true gait
/// phase), its sensors (noise, an injected spike) and its six drives (the
/// tensions applied, slack ropes). SimulatedPlc owns one per leg.
template <typename Scalar, typename Disturbance>
class SimulatedLeg {
 public:
  using Config = SimulatedPlcConfig<Scalar>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using State = typename LegModel<Scalar>::State;

  /// Validates (throws ConfigError naming the field).
  SimulatedLeg(const Config& config, const Disturbance& disturbance)
      : cfg_(validated(config)),
        plant_(
            LegModel<Scalar>(cfg_.leg), disturbance,
            GaitPhaseClock<Scalar>(cfg_.omega_rad_s, cfg_.speed_factor,
                                   cfg_.speed_factor > Scalar(2) ? cfg_.speed_factor : Scalar(2))),
        noise_(cfg_.noise) {
    reset();
  }

  // --- Fault injection (tests; not for the real-time path) -----------------

  /// Adds `delta_rad` to the measured angle of `joint` (0 hip, 1 knee) in the
  /// next feedback block only.
  void inject_spike(int joint, Scalar delta_rad) noexcept {
    if (joint >= 0 && joint < kJointsPerLeg) spike_[joint] += delta_rad;
  }
  /// D(φ) of the plant is multiplied by `scale` from now on (1 = nominal).
  void set_disturbance_scale(Scalar scale) noexcept { plant_.set_disturbance_scale(scale); }

  // --- Observation (tests, examples) --------------------------------------

  const Config& config() const noexcept { return cfg_; }
  /// True plant state [θ, θ̇] (rad, rad/s).
  const State& state() const noexcept { return plant_.state(); }
  Vector2 position_rad() const noexcept { return plant_.position_rad(); }
  Vector2 velocity_rad_s() const noexcept { return plant_.velocity_rad_s(); }
  /// The plant's true gait phase clock.
  const GaitPhaseClock<Scalar>& clock() const noexcept { return plant_.clock(); }
  /// The simulated leg (model, disturbance, RK4, true phase).
  const RigidLegPlant<Scalar, Disturbance>& plant() const noexcept { return plant_; }
  /// Rope tensions the drives apply now (N).
  const Ropes& applied_tensions_n() const noexcept { return applied_; }
  /// Joint torque the ropes produce at the true posture, A′(θ)T (N·m).
  Vector2 rope_torque_nm() const noexcept {
    return structure_matrix(cfg_.geometry, plant_.position_rad()) * applied_;
  }

 private:
  template <typename, typename, int>
  friend class SimulatedPlc;

  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }

  void reset() noexcept {
    plant_.set_state(cfg_.initial_position_rad, cfg_.initial_velocity_rad_s);
    plant_.clock().reset(cfg_.start_phase);
    applied_.setConstant(cfg_.preload_n);
    slack_.fill(false);
    spike_.setZero();
    at_rest_ = false;
    plant_.set_disturbance_scale(Scalar(1));
    noise_.reseed(cfg_.noise.seed);
  }

  /// The drives take `setpoint_n` (torque) clamped to [preload, max], or the
  /// preload; a slack rope transmits nothing. True when a setpoint was clamped.
  bool apply(bool torque, const Ropes& setpoint_n) noexcept {
    bool clamped = false;
    if (torque) {
      for (int i = 0; i < kRopesPerLeg; ++i) {
        const Scalar t = setpoint_n[i];
        const Scalar c =
            t < cfg_.preload_n ? cfg_.preload_n : (t > cfg_.max_tension_n ? cfg_.max_tension_n : t);
        clamped = clamped || c != t;
        applied_[i] = c;
      }
    } else {
      applied_.setConstant(cfg_.preload_n);
    }
    for (int i = 0; i < kRopesPerLeg; ++i)
      if (slack_[std::size_t(i)]) applied_[i] = 0;
    return clamped;
  }

  void set_at_rest(bool on) noexcept {
    if (on && !at_rest_) plant_.set_state(plant_.position_rad(), Vector2::Zero());
    at_rest_ = on;
  }

  void integrate_period() noexcept {
    if (at_rest_) return;
    const Scalar h = cfg_.period_s / Scalar(cfg_.substeps);
    for (int k = 0; k < cfg_.substeps; ++k) {
      const Vector2 tau_held =
          structure_matrix(cfg_.geometry, Vector2(plant_.state().template head<2>())) * applied_;
      const ClockStatus advanced = plant_.step(
          [&](const State& xs) noexcept {
            return cfg_.structure_per_stage
                       ? Vector2(structure_matrix(cfg_.geometry, Vector2(xs.template head<2>())) *
                                 applied_)
                       : tau_held;
          },
          h);
      if (advanced != ClockStatus::kOk) break;  // h > 0: only past 2^53 cycles
    }
  }

  /// This leg's part of the feedback block: θ, θ̇ (noise, spike), rope lengths, forces.
  void fill(BasicLegFeedback<Scalar>& leg) noexcept {
    const Vector2 q = plant_.position_rad(), dq = plant_.velocity_rad_s();
    if (noise_.enabled()) {
      noise_.apply(q, dq, leg.joint_angle_rad, leg.joint_velocity_rad_s);
    } else {
      leg.joint_angle_rad = q;
      leg.joint_velocity_rad_s = dq;
    }
    leg.joint_angle_rad += spike_;
    spike_.setZero();
    leg.rope_length_m = rope_lengths(cfg_.geometry, q);
    leg.rope_force_n = applied_;
  }

  Config cfg_;
  RigidLegPlant<Scalar, Disturbance> plant_;
  MeasurementNoise<Scalar> noise_;
  Ropes applied_{Ropes::Zero()};
  std::array<bool, kRopesPerLeg> slack_{};
  Vector2 spike_{Vector2::Zero()};
  bool at_rest_{false};
};

}  // namespace rlc
