// PD baseline the paper compares with: τ = −K_p e_f − K_d ė_f, clipped to
// ±τ_max. Same input/output, fault handling and safe torque (zero) as
// RepetitiveLearningController. For a fair comparison use
// pd_gains_matching(rlc_gains) (gains.hpp): identical linear feedback.
#pragma once

#include "rlc/control/controller_common.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/math.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <utility>

namespace rlc {

template <typename Scalar, int Dof, typename Trajectory>
requires PhaseTrajectory<Trajectory, Scalar, Dof>
class PdController {
 public:
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Gains = PdGains<Scalar, Dof>;
  using Input = ControlInput<Scalar, Dof>;
  using Output = ControlOutput<Scalar, Dof>;
  /// What trajectory().at_phase() returns: θ_d, θ̇_d, θ̈_d (rad, rad/s, rad/s²).
  using Reference = decltype(std::declval<const Trajectory&>().at_phase(Scalar{}, Scalar{}));

  /// Validates the gains (throws ConfigError naming field and value).
  PdController(const Trajectory& trajectory, const Gains& gains)
      : gains_(validated(gains)),
        trajectory_(trajectory),
        rate_per_speed_(Scalar(trajectory.omega_rad_s()) / (Scalar(2) * kPi<Scalar>)) {
    require_positive("pd.trajectory.omega_rad_s", Scalar(trajectory.omega_rad_s()));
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

 private:
  /// update() after its input checks: the control law at the reference `desired`.
  Output track(const Input& in, const Reference& desired) noexcept {
    Output out;
    const Vector e_f = in.position_rad - desired.position;
    const Vector de_f = in.velocity_rad_s - desired.velocity;
    if (!(e_f.allFinite() && de_f.allFinite())) {
      out.status = ControlStatus::kInvalidInput;
      return out;
    }
    if (!(e_f.cwiseAbs().maxCoeff() <= gains_.max_tracking_error_rad)) {
      out.status = ControlStatus::kTrackingErrorLimit;
      return out;
    }
    const Vector tau = -gains_.kp.cwiseProduct(e_f) - gains_.kd.cwiseProduct(de_f);
    detail::finish_output<Scalar, Dof>(tau, e_f, gains_.tau_max_nm, out);
    return out;
  }

  static const Gains& validated(const Gains& g) {
    g.validate();
    return g;
  }

  Gains gains_;
  Trajectory trajectory_;
  Scalar rate_per_speed_;
};

}  // namespace rlc
