// Computed-torque controller, the model-based comparison for the RLC:
//
//   τ = M(θ) (θ̈_d − K_p e − K_d ė) + C(θ,θ̇) θ̇ + G(θ) + E(θ) + V(θ̇),
//   e = θ − θ_d, ė = θ̇ − θ̇_d,
//
// i.e. the model's inverse dynamics (eq. 3 without D) at the commanded
// acceleration, then |τ_i| ≤ τ_max[i]. With the exact model, no disturbance and
// no clipping the closed loop is ë + K_d ė + K_p e = 0 per joint (K_p in 1/s²,
// K_d in 1/s): what the RLC reaches by learning, this one needs the model for.
// The periodic disturbance D of eq. (3) is not compensated.
//
// Same input, output, fault handling and safe torque (zero) as
// RepetitiveLearningController; nothing is learned.
#pragma once

#include "rlc/control/controller_common.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <concepts>
#include <limits>
#include <utility>

namespace rlc {

/// Gains of ComputedTorqueController. Defaults: ω_n = 10 rad/s, critically damped.
template <typename Scalar, int Dof>
struct ComputedTorqueGains {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  static constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();

  Vector kp_per_s2 = Vector::Constant(Scalar(100));  ///< K_p = ω_n², 1/s², ≥ 0
  Vector kd_per_s = Vector::Constant(Scalar(20));    ///< K_d = 2ζω_n, 1/s, ≥ 0
  Vector tau_max_nm = Vector::Constant(kInf);        ///< > 0
  Scalar max_tracking_error_rad{1};                  ///< > 0
  Scalar max_dt_s{Scalar(0.1)};                      ///< > 0

  void validate() const {
    using detail::require_each_joint;
    require_each_joint("computed_torque.kp_per_s2", kp_per_s2,
                       [](const std::string& f, Scalar x) { require_non_negative(f, x); });
    require_each_joint("computed_torque.kd_per_s", kd_per_s,
                       [](const std::string& f, Scalar x) { require_non_negative(f, x); });
    require_each_joint("computed_torque.tau_max_nm", tau_max_nm,
                       [](const std::string& f, Scalar x) { detail::require_bound(f, x); });
    detail::require_bound("computed_torque.max_tracking_error_rad", max_tracking_error_rad);
    require_positive("computed_torque.max_dt_s", max_dt_s);
  }
};

/// Computed-torque gains with an RLC's limits (τ_max, fault limit, max dt) and
/// the default error dynamics, for a comparison under the same saturation.
template <typename Scalar, int Dof>
ComputedTorqueGains<Scalar, Dof> computed_torque_gains_matching(const RlcGains<Scalar, Dof>& rlc) {
  ComputedTorqueGains<Scalar, Dof> g;
  g.tau_max_nm = rlc.tau_max_nm;
  g.max_tracking_error_rad = rlc.max_tracking_error_rad;
  g.max_dt_s = rlc.max_dt_s;
  return g;
}

/// A model with inverse dynamics τ = M θ̈ + C θ̇ + G + E + V (LegModel, N·m).
template <typename M, typename Scalar, int Dof>
concept InverseDynamicsModel = requires(const M& m, const Eigen::Matrix<Scalar, Dof, 1>& v) {
  { m.inverse_dynamics(v, v, v) }
  noexcept->std::convertible_to<Eigen::Matrix<Scalar, Dof, 1>>;
};

/// `Model`: e.g. LegModel<Scalar> (model/; Dof = 2), the plant's known dynamics.
template <typename Scalar, int Dof, typename Trajectory, typename Model>
requires PhaseTrajectory<Trajectory, Scalar, Dof> && InverseDynamicsModel<Model, Scalar, Dof>
class ComputedTorqueController {
 public:
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Gains = ComputedTorqueGains<Scalar, Dof>;
  using Input = ControlInput<Scalar, Dof>;
  using Output = ControlOutput<Scalar, Dof>;
  /// What trajectory().at_phase() returns: θ_d, θ̇_d, θ̈_d (rad, rad/s, rad/s²).
  using Reference = decltype(std::declval<const Trajectory&>().at_phase(Scalar{}, Scalar{}));

  /// Validates the gains (throws ConfigError naming field and value).
  ComputedTorqueController(const Trajectory& trajectory, const Model& model, const Gains& gains)
      : gains_(validated(gains)),
        trajectory_(trajectory),
        model_(model),
        rate_per_speed_(Scalar(trajectory.omega_rad_s()) / (Scalar(2) * kPi<Scalar>)) {
    require_positive("computed_torque.trajectory.omega_rad_s", Scalar(trajectory.omega_rad_s()));
  }

  /// One control period. noexcept, no allocation. e_s, D̂, L̂ᵀΦ outputs are zero.
  [[nodiscard]] Output update(const Input& in) noexcept {
    return update(in, detail::reference_for(trajectory_, in));
  }

  /// The same period with θ_d, θ̇_d, θ̈_d at (in.phase, in.speed_factor)
  /// evaluated by the caller: ControlLoop evaluates the reference once per
  /// period, for the supervisor's tracking check and for the controller.
  [[nodiscard]] Output update(const Input& in, const Reference& desired) noexcept {
    Output out;
    out.status = detail::check_control_input(in, gains_.max_dt_s, rate_per_speed_);
    if (out.status != ControlStatus::kOk) return out;
    return track(in, desired);
  }

  /// Convenience: phase, speed and time from a clock read at the start of the period.
  [[nodiscard]] Output update(const GaitPhaseClock<Scalar>& clock, const Vector& position_rad,
                              const Vector& velocity_rad_s, Scalar dt_s) noexcept {
    return update(control_input<Scalar, Dof>(clock, position_rad, velocity_rad_s, dt_s));
  }

  /// JointController: nothing is learned, so there is nothing to freeze.
  void set_learning_frozen(bool) noexcept {}

  const Gains& gains() const noexcept { return gains_; }
  const Trajectory& trajectory() const noexcept { return trajectory_; }
  const Model& model() const noexcept { return model_; }

 private:
  /// update() after its input checks: the control law at the reference `desired`.
  Output track(const Input& in, const Reference& desired) noexcept {
    Output out;
    const Vector e = in.position_rad - desired.position;
    const Vector de = in.velocity_rad_s - desired.velocity;
    if (!(e.allFinite() && de.allFinite() && desired.acceleration.allFinite())) {
      out.status = ControlStatus::kInvalidInput;
      return out;
    }
    if (!(e.cwiseAbs().maxCoeff() <= gains_.max_tracking_error_rad)) {
      out.status = ControlStatus::kTrackingErrorLimit;
      return out;
    }
    const Vector accel_rad_s2 =
        desired.acceleration - gains_.kp_per_s2.cwiseProduct(e) - gains_.kd_per_s.cwiseProduct(de);
    const Vector tau = model_.inverse_dynamics(in.position_rad, in.velocity_rad_s, accel_rad_s2);
    detail::finish_output<Scalar, Dof>(tau, e, gains_.tau_max_nm, out);
    return out;
  }

  static const Gains& validated(const Gains& g) {
    g.validate();
    return g;
  }

  Gains gains_;
  Trajectory trajectory_;
  Model model_;
  Scalar rate_per_speed_;
};

}  // namespace rlc
