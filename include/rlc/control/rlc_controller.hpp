// Repetitive learning controller — paper eq. (19), joint space:
//
//   τ = −K_p e_f − K_s e_s + g ( D̂(φ) − r(e_s) L̂ᵀΦ ),
//
// r = element-wise sgn (paper) or sat(e_s/ε) (boundary layer), g ∈ [0, 1] the
// guidance scale on the feed-forward terms (g = 1: the paper's law), then
// |τ_i| ≤ τ_max[i]. Learning: k̂ by eq. (18) (PeriodicDisturbanceLearner), L̂
// by eq. (12) (ImpedanceBoundLaw), both integrated over the period with e_s held.
//
// One update() per control period, at its start: the torque uses the learned
// state from before the period, then both laws are integrated over [t, t+dt].
// Anti-windup: on a joint clipped to τ_max its row of k̂ is not updated, and L̂
// (shared by all joints) is not updated when any joint is clipped.
//
// Faults (NaN/Inf in θ, θ̇, phase, speed or time; speed < 0; dt not finite,
// ≤ 0 or > max_dt_s; more than one gait cycle per period; |e_f| above
// max_tracking_error_rad): the output is the SAFE TORQUE = ZERO on every joint
// (the drives then hold only their rope pretension; what happens next is the
// safety layer's decision), all diagnostics are zero, and no learned quantity
// (k̂, L̂) changes.
#pragma once

#include "rlc/basis/periodic_hat_basis.hpp"
#include "rlc/control/controller_common.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/tracking_errors.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/math.hpp"
#include "rlc/learning/impedance_bound_law.hpp"
#include "rlc/learning/periodic_disturbance_learner.hpp"
#include "rlc/learning/schedules.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <cmath>
#include <utility>

namespace rlc {

/// `Trajectory`: e.g. JointTrajectory<Scalar, Dof, Order> (see PhaseTrajectory).
/// `Basis`: PeriodicHatBasis<Scalar, N> (N fixed: k̂ fixed-size) or
/// PeriodicHatBasis<Scalar> (N = gains.basis_size, k̂ allocated once).
/// `Schedule`: h(t) of eq. (12), default the paper's 1/(1+t)².
template <typename Scalar, int Dof, typename Trajectory,
          typename Basis = PeriodicHatBasis<Scalar, Eigen::Dynamic>,
          typename Schedule = InverseSquareSchedule<Scalar>>
requires PhaseTrajectory<Trajectory, Scalar, Dof> && DecaySchedule<Schedule, Scalar>
class RepetitiveLearningController {
 public:
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Vector4 = Eigen::Matrix<Scalar, 4, 1>;
  using Gains = RlcGains<Scalar, Dof>;
  using Input = ControlInput<Scalar, Dof>;
  using Output = ControlOutput<Scalar, Dof>;
  /// What trajectory().at_phase() returns: θ_d, θ̇_d, θ̈_d (rad, rad/s, rad/s²).
  using Reference = decltype(std::declval<const Trajectory&>().at_phase(Scalar{}, Scalar{}));
  using Learner = PeriodicDisturbanceLearner<Scalar, Dof, Basis>;
  using ImpedanceLaw = ImpedanceBoundLaw<Scalar, Schedule>;

  /// Validates the gains (throws ConfigError naming field and value).
  RepetitiveLearningController(const Trajectory& trajectory, const Gains& gains,
                               const Schedule& schedule = Schedule{})
      : gains_(validated(gains)),
        trajectory_(trajectory),
        learner_(Basis(gains.basis_size), gains.learner_config()),
        impedance_(gains.impedance_config(), schedule),
        guidance_(gains.guidance),
        rate_per_speed_(Scalar(trajectory.omega_rad_s()) / (Scalar(2) * kPi<Scalar>)) {
    require_positive("rlc.trajectory.omega_rad_s", Scalar(trajectory.omega_rad_s()));
  }

  /// One control period (see the file comment). noexcept, no allocation.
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

  /// Convenience: phase, speed and elapsed time from a clock read at the start
  /// of the period (advance the clock by dt_s afterwards).
  [[nodiscard]] Output update(const GaitPhaseClock<Scalar>& clock, const Vector& position_rad,
                              const Vector& velocity_rad_s, Scalar dt_s) noexcept {
    return update(control_input<Scalar, Dof>(clock, position_rad, velocity_rad_s, dt_s));
  }

  /// Freezes / resumes both learning laws (torque still uses what was learned).
  void freeze_learning() noexcept {
    learner_.freeze();
    impedance_.freeze();
  }
  void resume_learning() noexcept {
    learner_.resume();
    impedance_.resume();
  }
  /// JointController: the loop applies a supervisor's freeze_learning through this.
  void set_learning_frozen(bool frozen) noexcept {
    if (frozen)
      freeze_learning();
    else
      resume_learning();
  }
  bool learning_frozen() const noexcept { return learner_.frozen() && impedance_.frozen(); }
  /// k̂ = 0, L̂ = L̂(0) (e.g. a new patient).
  void reset_learning() noexcept {
    learner_.reset();
    impedance_.reset();
  }

  /// Guidance scale g ∈ [0, 1]; kInvalidInput (unchanged) otherwise.
  [[nodiscard]] ControlStatus set_guidance(Scalar g) noexcept {
    if (!(g >= Scalar(0) && g <= Scalar(1))) return ControlStatus::kInvalidInput;
    guidance_ = g;
    return ControlStatus::kOk;
  }
  Scalar guidance() const noexcept { return guidance_; }

  /// dφ/dt at speed factor 1 (1/s).
  Scalar nominal_phase_rate_hz() const noexcept { return rate_per_speed_; }
  const Gains& gains() const noexcept { return gains_; }
  const Trajectory& trajectory() const noexcept { return trajectory_; }
  /// The learners (export/import of a patient's profile, freeze of one law).
  Learner& disturbance_learner() noexcept { return learner_; }
  const Learner& disturbance_learner() const noexcept { return learner_; }
  ImpedanceLaw& impedance_law() noexcept { return impedance_; }
  const ImpedanceLaw& impedance_law() const noexcept { return impedance_; }

 private:
  /// update() after its input checks: the control law at the reference `desired`.
  Output track(const Input& in, const Reference& desired) noexcept {
    Output out;
    const Scalar phase = wrap_phase(in.phase);
    const auto e = compute_tracking_errors<Scalar, Dof>(in.position_rad, in.velocity_rad_s, desired,
                                                        gains_.lambda);
    if (!(e.e_s.allFinite() && e.ddtheta_r.allFinite() && e.dtheta_r.allFinite())) {
      out.status = ControlStatus::kInvalidInput;
      return out;
    }
    if (!(e.e_f.cwiseAbs().maxCoeff() <= gains_.max_tracking_error_rad)) {
      out.status = ControlStatus::kTrackingErrorLimit;
      return out;
    }
    const Vector4 phi =
        impedance_regressor<Scalar, Dof>(in.velocity_rad_s, e.dtheta_r, e.ddtheta_r);
    const Scalar robust_nm = impedance_.bound_nm(phi);
    const Vector d_hat = learner_.estimate(
        gains_.learning_lead_s > Scalar(0)
            ? wrap_phase(phase + gains_.learning_lead_s * in.speed_factor * rate_per_speed_)
            : phase);
    Vector r;
    if (gains_.robust == RobustTerm::kSign) {
      for (int i = 0; i < Dof; ++i) r[i] = sign(e.e_s[i]);
    } else {
      const Scalar inv_eps = Scalar(1) / gains_.boundary_layer_rad_s;
      for (int i = 0; i < Dof; ++i) r[i] = saturate_unit(e.e_s[i] * inv_eps);
    }
    Vector tau = -gains_.kp.cwiseProduct(e.e_f) - gains_.ks.cwiseProduct(e.e_s) +
                 guidance_ * (d_hat - robust_nm * r);
    if (!tau.allFinite()) {
      out.status = ControlStatus::kInvalidInput;
      return out;
    }
    const bool any_saturated =
        detail::saturate_torque<Scalar, Dof>(tau, gains_.tau_max_nm, out.saturated);

    // Learning over [t, t + dt] (eqs. 18, 12), with anti-windup.
    const bool hold = any_saturated && gains_.freeze_learning_on_saturation;
    typename Learner::JointMask learn;
    for (int i = 0; i < Dof; ++i) {
      const auto k = static_cast<std::size_t>(i);
      learn[k] = !(out.saturated[k] && gains_.freeze_learning_on_saturation);
    }
    out.learner_status =
        learner_.update(phase, in.speed_factor * rate_per_speed_, e.e_s, in.dt_s, learn);
    if (!hold) out.impedance_status = impedance_.update(e.e_s.norm(), phi, in.time_s, in.dt_s);

    out.torque_nm = tau;
    out.e_f_rad = e.e_f;
    out.e_s_rad_s = e.e_s;
    out.disturbance_nm = d_hat;
    out.robust_bound_nm = robust_nm;
    // A law that refused its (already checked) inputs outranks saturation: it is the anomaly.
    if (rejected(out.learner_status) || rejected(out.impedance_status))
      out.status = ControlStatus::kLearningRejected;
    else if (any_saturated)
      out.status = ControlStatus::kSaturated;
    else if (learner_.frozen() || impedance_.frozen())
      out.status = ControlStatus::kFrozen;
    return out;
  }

  static constexpr bool rejected(LearnerStatus s) noexcept {
    return s != LearnerStatus::kOk && s != LearnerStatus::kFrozen;
  }

  static const Gains& validated(const Gains& g) {
    g.validate();
    if (Basis::kSize != Eigen::Dynamic && g.basis_size != Basis::kSize)
      detail::throw_config_error(
          "rlc.basis_size", g.basis_size,
          "differs from the compile-time basis size " + std::to_string(Basis::kSize));
    return g;
  }

  Gains gains_;
  Trajectory trajectory_;
  Learner learner_;
  ImpedanceLaw impedance_;
  Scalar guidance_;
  Scalar rate_per_speed_;
};

}  // namespace rlc
