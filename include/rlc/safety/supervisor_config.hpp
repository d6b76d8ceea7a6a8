// Limits and watchdog windows of the safety supervisor, validated at
// configuration (ConfigError naming the field and its value).
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/trajectory/range_of_motion.hpp"

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace rlc {

/// Supervisor configuration for `Dof` joints and `Ropes` ropes (one leg: kJointsPerLeg,
/// kRopesPerLeg).
///
/// Range of motion. `position_limits` are the anatomical (or tighter, per
/// patient) limits. Two tolerances widen them, for two different purposes:
///  - `trajectory_tolerance_rad` (default 0.1°) applies to the desired gait,
///    checked once at configuration. The paper's gait touches −0.03° knee
///    flexion (slight hyperextension) at φ ≈ 0.93; a 0.1° tolerance accepts
///    that fitted-data artefact and nothing a clinician would call a
///    hyperextension. A trajectory beyond it is refused (ConfigError).
///  - `position_margin_rad` (default 5° per joint) applies to the MEASURED
///    angles every period: tracking error and sensor noise must not trip the
///    limit while the reference itself sits on it — an untrained controller's
///    first gait cycle misses the knee's 0° by up to ~4° in the default
///    scenario, σ = 0.1° noise adds ~0.5° at 5σ. 5° of knee hyperextension is
///    within the passive range of a healthy knee (5–10°); tighten it per
///    patient together with the limits.
template <typename Scalar, int Dof, int Ropes = 6>
struct SupervisorConfig {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;

  Scalar period_s{Scalar(0.001)};  ///< control period (s), > 0 (for the jump check)
  JointLimits<Scalar, Dof> position_limits{Vector::Constant(-kPi<Scalar>),
                                           Vector::Constant(kPi<Scalar>)};  ///< rad
  Vector position_margin_rad = Vector::Constant(deg_to_rad(Scalar(5)));     ///< ≥ 0
  Scalar trajectory_tolerance_rad{deg_to_rad(Scalar(0.1))};                 ///< ≥ 0
  Vector max_velocity_rad_s = Vector::Constant(Scalar(5));                  ///< > 0
  /// |θ_k − θ_prev| ≤ max_velocity·Δt + max_position_jump_rad between fresh samples
  /// Δt apart, else kSensorJump (a sensor spike). Above the noise (σ_Δθ ≈ 0.14°).
  Scalar max_position_jump_rad{deg_to_rad(Scalar(3))};
  Vector max_tracking_error_rad = Vector::Constant(deg_to_rad(Scalar(15)));  ///< > 0
  Vector max_torque_nm = Vector::Constant(Scalar(100));                      ///< > 0
  TensionLimits<Scalar, Ropes> tension{};  ///< [T_min, T_max] (N); T_min is the safe preload
  /// Consecutive periods without fresh feedback (read failed, or the sequence
  /// echo did not advance) bridged without a fault: SafetyVerdict::kSafeOutput
  /// (controller skipped, every rope at T_min); one more latches
  /// kFeedbackTimeout / kFeedbackStale. 0: fault at the first.
  int max_stale_periods{2};
  /// Within that window, the first periods without fresh feedback repeat the
  /// last supervised command (SafetyVerdict::kHoldLast) instead of the
  /// preload, for at most this long (s: 0, the preload at once, or at least
  /// one period; the whole periods within it count; never
  /// longer than the stale window, which latches the fault). A PLC
  /// that echoes every other period then gets a steady command, not a square
  /// wave between the training tensions and T_min.
  Scalar hold_last_command_s{Scalar(0)};
  /// Measured rope force against the tension the PLC took over (the command
  /// it echoes): more than rope_force_tolerance_n off for longer than
  /// rope_force_time_s latches kRopeForce naming the rope (a slack or broken
  /// rope, a failing drive or load cell). Checked while the PLC executes torque.
  Scalar rope_force_tolerance_n{Scalar(25)};  ///< N, > 0 (inf: off)
  Scalar rope_force_time_s{Scalar(0.05)};     ///< s, ≥ 0
  /// Consecutive failed command writes tolerated; one more: kCommandHeartbeat.
  int max_write_failures{2};
  /// Consecutive periods the tension solver may miss τ (kInfeasible,
  /// kDegenerate, kIterationLimit; tensions still within bounds).
  int max_infeasible_periods{20};
  /// Latch kPlcFault on PLC fault bits, e-stop or watchdog in the feedback.
  bool check_plc_status{true};

  /// Throws ConfigError naming the field.
  void validate() const {
    require_positive("supervisor.period_s", period_s);
    for (int i = 0; i < Dof; ++i) {
      const auto f = [i](const char* name) { return detail::indexed(name, i); };
      require_finite(f("supervisor.position_limits.lower_rad"), position_limits.lower_rad[i]);
      require_finite(f("supervisor.position_limits.upper_rad"), position_limits.upper_rad[i]);
      if (!(position_limits.lower_rad[i] < position_limits.upper_rad[i]))
        detail::throw_config_error(f("supervisor.position_limits.lower_rad"),
                                   position_limits.lower_rad[i], "must be below the upper limit");
      require_non_negative(f("supervisor.position_margin_rad"), position_margin_rad[i]);
      require_positive(f("supervisor.max_velocity_rad_s"), max_velocity_rad_s[i]);
      require_positive(f("supervisor.max_tracking_error_rad"), max_tracking_error_rad[i]);
      require_positive(f("supervisor.max_torque_nm"), max_torque_nm[i]);
    }
    require_non_negative("supervisor.trajectory_tolerance_rad", trajectory_tolerance_rad);
    require_positive("supervisor.max_position_jump_rad", max_position_jump_rad);
    tension.validate();
    if (max_stale_periods < 0)
      detail::throw_config_error("supervisor.max_stale_periods", max_stale_periods, "must be >= 0");
    require_non_negative("supervisor.hold_last_command_s", hold_last_command_s);
    require_zero_or_a_period("supervisor.hold_last_command_s", double(hold_last_command_s),
                             "supervisor.period_s", double(period_s));
    if (!(rope_force_tolerance_n > 0))
      detail::throw_config_error("supervisor.rope_force_tolerance_n", rope_force_tolerance_n,
                                 "must be > 0 (inf: no check)");
    require_non_negative("supervisor.rope_force_time_s", rope_force_time_s);
    require_finite("supervisor.rope_force_time_s", rope_force_time_s);
    if (max_write_failures < 0)
      detail::throw_config_error("supervisor.max_write_failures", max_write_failures,
                                 "must be >= 0");
    if (max_infeasible_periods < 0)
      detail::throw_config_error("supervisor.max_infeasible_periods", max_infeasible_periods,
                                 "must be >= 0");
  }
};

namespace presets {

/// Supervisor defaults for one leg [hip, knee] at 1 kHz: the human range of
/// motion (hip −30°…120°, knee 0°…120°); velocity limits 4 / 6 rad/s (about 3×
/// the paper gait's peaks of 1.2 / 2.1 rad/s); tracking error 15° (above the
/// matched PD's 11° peak and the RLC's first-cycle 6°); torque 60 / 40 N·m
/// (tuned_default's τ_max: the controller saturates first); ropes 10…400 N.
template <typename Scalar>
SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg> leg_supervisor() {
  SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg> c;
  c.position_limits = human_leg_limits<Scalar>();
  c.max_velocity_rad_s << Scalar(4), Scalar(6);
  c.max_torque_nm << Scalar(60), Scalar(40);
  c.tension = TensionLimits<Scalar, kRopesPerLeg>::common(Scalar(10), Scalar(400));
  return c;
}

}  // namespace presets
}  // namespace rlc
