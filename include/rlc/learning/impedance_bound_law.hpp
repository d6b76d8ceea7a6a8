// Impedance-bound law — paper Theorem 1, eqs. (11)–(12):
//
//   Φ = [1, ‖θ̇‖, ‖θ̇‖‖θ̇_r‖, ‖θ̈_r‖]ᵀ,   ‖F‖ ≤ L*ᵀΦ,
//   dL̂/dt = ψ ( ‖e_s‖ Φ − h(t) L̂ ),     L̂ kept in [0, L̄] per component.
//
// Step scheme: with ‖e_s‖, Φ held over [t, t+dt] and h taken at the midpoint
// h_m = h(t + dt/2), the linear ODE is solved exactly:
//   x = ψ h_m dt,  L̂(t+dt) = L̂ e^{−x} + ψ dt ‖e_s‖Φ · (1 − e^{−x})/x
// ((1 − e^{−x})/x → 1 as h → 0, computed with expm1, or by its Taylor series
// when x³/24 < ε — the paper's ψ = 2e-7 gives x ~ 1e-10; no division by h).
// Exact for constant h; for the paper's h(t) it is second order in dt (the
// midpoint rule for ∫h). Then L̂ is clamped to [0, L̄].
//
// Dead zone (dead_zone_rad_s = δ ≥ 0, 0 = the paper's law): the drive uses
// (‖e_s‖ − δ)⁺ in place of ‖e_s‖. Why: with measurement noise ‖e_s‖ never
// vanishes while h(t) → 0 removes the leakage, so eq. (12) integrates the
// noise and L̂ climbs to L̄ over a long session, raising the robust gain on
// the noise (1000-cycle soak, σ_θ = 0.1°: L̂ reaches L̄ and the error doubles).
// δ above the noise level of ‖e_s‖ stops that; L̂ still adapts to real
// tracking errors. The drive stays continuous in ‖e_s‖.
#pragma once

#include "rlc/core/validation.hpp"
#include "rlc/learning/schedules.hpp"
#include "rlc/learning/status.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <string>

namespace rlc {

/// Φ of eq. (11) from the measured velocity θ̇ and the reference θ̇_r, θ̈_r.
template <typename Scalar, int Dof>
Eigen::Matrix<Scalar, 4, 1> impedance_regressor(
    const Eigen::Matrix<Scalar, Dof, 1>& velocity_rad_s,
    const Eigen::Matrix<Scalar, Dof, 1>& reference_velocity_rad_s,
    const Eigen::Matrix<Scalar, Dof, 1>& reference_acceleration_rad_s2) noexcept {
  const Scalar v = velocity_rad_s.norm();
  Eigen::Matrix<Scalar, 4, 1> phi;
  phi << Scalar(1), v, v * reference_velocity_rad_s.norm(), reference_acceleration_rad_s2.norm();
  return phi;
}

template <typename Scalar>
struct ImpedanceBoundConfig {
  using Vector4 = Eigen::Matrix<Scalar, 4, 1>;
  Scalar psi{Scalar(2e-7)};  ///< ψ ≥ 0 (paper Table 2: 2e-7)
  Vector4 l_max = Vector4::Constant(std::numeric_limits<Scalar>::infinity());  ///< L̄ (+inf: none)
  Vector4 l_initial = Vector4::Zero();  ///< L̂(0), in [0, L̄]
  Scalar dead_zone_rad_s{0};            ///< δ ≥ 0 on ‖e_s‖ (file comment); 0: none (paper)

  /// Throws ConfigError naming field and value.
  void validate() const {
    require_non_negative("impedance.psi", psi);
    require_non_negative("impedance.dead_zone_rad_s", dead_zone_rad_s);
    for (int k = 0; k < 4; ++k) {
      const std::string idx = detail::indexed("", k);
      detail::require_non_negative_bound("impedance.l_max" + idx, l_max[k]);
      require_non_negative("impedance.l_initial" + idx, l_initial[k]);
      if (l_initial[k] > l_max[k])
        detail::throw_config_error("impedance.l_initial" + idx, l_initial[k],
                                   "must not exceed l_max");
    }
  }
};

template <typename Scalar, typename Schedule = InverseSquareSchedule<Scalar>>
requires DecaySchedule<Schedule, Scalar>
class ImpedanceBoundLaw {
 public:
  using Vector4 = Eigen::Matrix<Scalar, 4, 1>;
  using Config = ImpedanceBoundConfig<Scalar>;

  explicit ImpedanceBoundLaw(const Config& config, const Schedule& schedule = Schedule{})
      : config_(config), schedule_(schedule), l_(config.l_initial) {
    config_.validate();
  }

  /// L̂ (components in the units that make L̂ᵀΦ a torque, N·m).
  const Vector4& estimate() const noexcept { return l_; }
  /// L̂ᵀΦ (N·m).
  Scalar bound_nm(const Vector4& phi) const noexcept { return l_.dot(phi); }
  const Config& config() const noexcept { return config_; }
  const Schedule& schedule() const noexcept { return schedule_; }

  /// One step of eq. (12) over [t_s, t_s + dt_s] with ‖e_s‖ (rad/s) and Φ held;
  /// t_s ≥ 0 is the time since start.
  [[nodiscard]] LearnerStatus update(Scalar e_s_norm, const Vector4& phi, Scalar t_s,
                                     Scalar dt_s) noexcept {
    if (frozen_) return LearnerStatus::kFrozen;
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return LearnerStatus::kInvalidStep;
    if (!(std::isfinite(e_s_norm) && e_s_norm >= Scalar(0)) || !phi.allFinite() ||
        !(std::isfinite(t_s) && t_s >= Scalar(0)))
      return LearnerStatus::kInvalidInput;
    const Scalar h = schedule_(t_s + Scalar(0.5) * dt_s);
    if (!(std::isfinite(h) && h >= Scalar(0))) return LearnerStatus::kInvalidInput;
    const Scalar x = config_.psi * h * dt_s;
    Scalar em;           // e^{−x} − 1
    Scalar phi1;         // (1 − e^{−x})/x
    if (x < small_x_) {  // series, truncation error < ε relative
      phi1 = Scalar(1) - x * (Scalar(0.5) - x * (Scalar(1) / Scalar(6)));
      em = -x * phi1;
    } else {
      em = std::expm1(-x);
      phi1 = -em / x;
    }
    const Scalar excess = e_s_norm > config_.dead_zone_rad_s ? e_s_norm - config_.dead_zone_rad_s
                                                             : Scalar(0);  // (‖e_s‖ − δ)⁺
    const Scalar drive = config_.psi * dt_s * excess * phi1;
    Vector4 next = l_ + em * l_ + drive * phi;
    next = next.cwiseMax(Scalar(0)).cwiseMin(config_.l_max);  // clamp to [0, L̄]
    if (!next.allFinite()) return LearnerStatus::kInvalidInput;
    l_ = next;
    return LearnerStatus::kOk;
  }

  void freeze() noexcept { frozen_ = true; }
  void resume() noexcept { frozen_ = false; }
  bool frozen() const noexcept { return frozen_; }
  /// L̂ = L̂(0) from the configuration. The frozen flag is kept.
  void reset() noexcept { l_ = config_.l_initial; }

  /// Restores a saved L̂, all or nothing: kOutOfBounds unless finite and in [0, L̄].
  [[nodiscard]] LearnerStatus set_estimate(const Vector4& l) noexcept {
    for (int k = 0; k < 4; ++k)
      if (!(std::isfinite(l[k]) && l[k] >= Scalar(0) && l[k] <= config_.l_max[k]))
        return LearnerStatus::kOutOfBounds;
    l_ = l;
    return LearnerStatus::kOk;
  }

 private:
  Config config_;
  Schedule schedule_;
  Vector4 l_;
  // Below this x the 3-term series of (1 − e^{−x})/x is exact to rounding.
  Scalar small_x_{std::cbrt(Scalar(24) * std::numeric_limits<Scalar>::epsilon())};
  bool frozen_{false};
};

}  // namespace rlc
