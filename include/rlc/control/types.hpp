// Inputs, outputs and status shared by the joint-space controllers.
#pragma once

#include "rlc/learning/status.hpp"

#include <Eigen/Core>

#include <array>
#include <concepts>
#include <cstdint>
#include <string_view>

namespace rlc {

enum class ControlStatus : std::uint8_t {
  kOk = 0,
  kSaturated,           ///< torque clipped to τ_max on some joint; learning skipped there
  kFrozen,              ///< learning frozen by the user; torque computed as usual
  kInvalidInput,        ///< NaN/Inf in θ, θ̇, phase or time, or speed < 0: safe torque
  kInvalidStep,         ///< dt not finite, ≤ 0 or > max_dt_s: safe torque
  kTrackingErrorLimit,  ///< some |e_f| above max_tracking_error_rad: safe torque
  /// A learning law refused its inputs (see ControlOutput's learner statuses):
  /// torque computed as usual, that law learned nothing this period.
  kLearningRejected,
};

/// True for the statuses that output the safe torque and change nothing.
[[nodiscard]] constexpr bool is_fault(ControlStatus s) noexcept {
  return s == ControlStatus::kInvalidInput || s == ControlStatus::kInvalidStep ||
         s == ControlStatus::kTrackingErrorLimit;
}

[[nodiscard]] constexpr std::string_view to_string(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kSaturated:
      return "saturated";
    case ControlStatus::kFrozen:
      return "frozen";
    case ControlStatus::kInvalidInput:
      return "invalid_input";
    case ControlStatus::kInvalidStep:
      return "invalid_step";
    case ControlStatus::kTrackingErrorLimit:
      return "tracking_error_limit";
    case ControlStatus::kLearningRejected:
      return "learning_rejected";
  }
  return "unknown";
}

/// One control period's measurements.
template <typename Scalar, int Dof>
struct ControlInput {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  Scalar phase{0};         ///< gait phase at the start of the period (wrapped onto [0,1))
  Scalar speed_factor{1};  ///< × nominal speed: dφ/dt = speed·ω/2π, ω of the trajectory
  Scalar time_s{0};        ///< time since start (s), drives h(t) of eq. (12)
  Vector position_rad = Vector::Zero();    ///< measured θ
  Vector velocity_rad_s = Vector::Zero();  ///< measured θ̇
  Scalar dt_s{0};                          ///< length of the period (s); the torque is held over it
};

/// The input of one period from a phase clock read at its start (advance the
/// clock by dt_s afterwards).
template <typename Scalar, int Dof, typename Clock>
ControlInput<Scalar, Dof> control_input(const Clock& clock,
                                        const Eigen::Matrix<Scalar, Dof, 1>& position_rad,
                                        const Eigen::Matrix<Scalar, Dof, 1>& velocity_rad_s,
                                        Scalar dt_s) noexcept {
  ControlInput<Scalar, Dof> in;
  in.phase = clock.phase();
  in.speed_factor = clock.speed_factor();
  in.time_s = clock.elapsed_s();
  in.position_rad = position_rad;
  in.velocity_rad_s = velocity_rad_s;
  in.dt_s = dt_s;
  return in;
}

/// Torque to hold over the period, status and diagnostics. On a fault the
/// torque is the safe torque (zero, see the controllers) and every diagnostic is zero.
template <typename Scalar, int Dof>
struct ControlOutput {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  Vector torque_nm = Vector::Zero();
  ControlStatus status{ControlStatus::kOk};
  Vector e_f_rad = Vector::Zero();         ///< θ − θ_e
  Vector e_s_rad_s = Vector::Zero();       ///< ė_f + Λ e_f (PD: zero)
  Vector disturbance_nm = Vector::Zero();  ///< D̂(φ) before the guidance scale (PD: zero)
  Scalar robust_bound_nm{0};               ///< L̂ᵀΦ before the guidance scale (PD: zero)
  std::array<bool, Dof> saturated{};       ///< joint i clipped to ±τ_max[i]
  /// What the learning laws returned this period (RLC: k̂ of eq. 18 and L̂ of
  /// eq. 12; kOk also when the law did not run: a fault, saturation, PD).
  LearnerStatus learner_status{LearnerStatus::kOk};
  LearnerStatus impedance_status{LearnerStatus::kOk};
};

/// What the controllers need of a trajectory: the desired state at (phase,
/// speed) and the nominal ω (rad/s). JointTrajectory satisfies it.
template <typename T, typename Scalar, int Dof>
concept PhaseTrajectory = requires(const T& t, Scalar phase, Scalar speed) {
  { t.at_phase(phase, speed) }
  noexcept;
  { t.at_phase(phase, speed).position } -> std::convertible_to<Eigen::Matrix<Scalar, Dof, 1>>;
  { t.at_phase(phase, speed).velocity } -> std::convertible_to<Eigen::Matrix<Scalar, Dof, 1>>;
  { t.at_phase(phase, speed).acceleration } -> std::convertible_to<Eigen::Matrix<Scalar, Dof, 1>>;
  { t.omega_rad_s() } -> std::convertible_to<Scalar>;
};

}  // namespace rlc
