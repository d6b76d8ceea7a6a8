// Periodic disturbance models D(φ) of paper eq. (3), functions of the gait
// phase φ (one cycle = 1; any real is wrapped onto [0, 1)). They return the
// torque vector [hip, knee] in N·m as it enters eq. (3) on the left side, so
// the plant is driven by τ − D. Evaluation is noexcept and allocation-free.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace rlc {

/// D ≡ 0.
template <typename Scalar>
struct NoDisturbance {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  Vector2 operator()(Scalar /*phase*/) const noexcept { return Vector2::Zero(); }
  Vector2 evaluate(Scalar phase) const noexcept { return (*this)(phase); }
};

/// The paper's periodic step (docs/design.md §5, foot-support resistance during
/// stance): D = amplitude_nm while the wrapped phase lies in the window
/// [start_phase, start_phase + duty_fraction) (taken modulo 1), else 0.
/// Default: +5 N·m hip, −2.5 N·m knee over the first 60 % of each cycle.
template <typename Scalar>
class PeriodicStepDisturbance {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;

  struct Parameters {
    Vector2 amplitude_nm{Scalar(5), Scalar(-2.5)};
    Scalar duty_fraction = Scalar(0.6);  ///< in [0, 1]
    Scalar start_phase = Scalar(0);      ///< in [0, 1)
  };

  PeriodicStepDisturbance() : PeriodicStepDisturbance(Parameters{}) {}

  /// Throws ConfigError naming the field.
  explicit PeriodicStepDisturbance(const Parameters& p) : p_(p) {
    require_each("step_disturbance.amplitude_nm", p.amplitude_nm,
                 [](const std::string& f, Scalar v) { require_finite(f, v); });
    require_in_range("step_disturbance.duty_fraction", p.duty_fraction, Scalar(0), Scalar(1));
    require_in_range("step_disturbance.start_phase", p.start_phase, Scalar(0), Scalar(1));
    if (!(p.start_phase < Scalar(1)))
      detail::throw_config_error("step_disturbance.start_phase", p.start_phase, "must be < 1");
  }

  const Parameters& parameters() const noexcept { return p_; }

  /// True when φ is inside the duty window.
  bool active(Scalar phase) const noexcept {
    if (p_.duty_fraction >= Scalar(1)) return true;
    const Scalar rel = wrap_phase(wrap_phase(phase) - p_.start_phase);
    return rel < p_.duty_fraction;
  }

  Vector2 operator()(Scalar phase) const noexcept {
    return active(phase) ? p_.amplitude_nm : Vector2::Zero();
  }
  Vector2 evaluate(Scalar phase) const noexcept { return (*this)(phase); }

 private:
  Parameters p_;
};

/// Smooth periodic disturbance with `Harmonics` harmonics per joint:
///   D_i(φ) = offset_i + Σ_{n=1..H} [cos_i,n cos(2πnφ) + sin_i,n sin(2πnφ)]
/// evaluated from one sin/cos pair by the angle-addition recurrence.
/// The default is the H-term Fourier approximation of the default step.
template <typename Scalar, int Harmonics = 3>
class SmoothPeriodicDisturbance {
 public:
  static_assert(Harmonics >= 1, "SmoothPeriodicDisturbance needs at least one harmonic");
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Coefficients = Eigen::Matrix<Scalar, 2, Harmonics>;
  static constexpr int kHarmonics = Harmonics;

  struct Parameters {
    Vector2 offset_nm = Vector2::Zero();
    Coefficients cos_nm = Coefficients::Zero();  ///< row = joint, column n−1 = harmonic n
    Coefficients sin_nm = Coefficients::Zero();
  };

  SmoothPeriodicDisturbance()
      : SmoothPeriodicDisturbance(from_step(PeriodicStepDisturbance<Scalar>{})) {}

  /// Throws ConfigError naming the field for non-finite coefficients.
  explicit SmoothPeriodicDisturbance(const Parameters& p) : p_(p) {
    const auto fin = [](const std::string& f, Scalar v) { require_finite(f, v); };
    require_each("smooth_disturbance.offset_nm", p.offset_nm, fin);
    require_each("smooth_disturbance.cos_nm", p.cos_nm, fin);
    require_each("smooth_disturbance.sin_nm", p.sin_nm, fin);
  }

  /// The first `Harmonics` Fourier terms of a step disturbance: for a window
  /// [φ0, φ0 + d), offset = A d, and for harmonic n
  ///   cos = A [sin 2πn(φ0+d) − sin 2πnφ0] / (πn),
  ///   sin = A [cos 2πnφ0 − cos 2πn(φ0+d)] / (πn).
  static Parameters from_step(const PeriodicStepDisturbance<Scalar>& step) noexcept {
    const auto& s = step.parameters();
    Parameters p;
    p.offset_nm = s.amplitude_nm * s.duty_fraction;
    const Scalar two_pi = Scalar(2) * kPi<Scalar>;
    for (int n = 1; n <= Harmonics; ++n) {
      const Scalar a0 = two_pi * Scalar(n) * s.start_phase;
      const Scalar a1 = two_pi * Scalar(n) * (s.start_phase + s.duty_fraction);
      const Scalar k = Scalar(1) / (kPi<Scalar> * Scalar(n));
      p.cos_nm.col(n - 1) = s.amplitude_nm * (k * (std::sin(a1) - std::sin(a0)));
      p.sin_nm.col(n - 1) = s.amplitude_nm * (k * (std::cos(a0) - std::cos(a1)));
    }
    return p;
  }

  const Parameters& parameters() const noexcept { return p_; }

  Vector2 operator()(Scalar phase) const noexcept {
    const Scalar x = Scalar(2) * kPi<Scalar> * wrap_phase(phase);
    const Scalar c1 = std::cos(x), s1 = std::sin(x);
    Scalar cn = c1, sn = s1;
    Vector2 d = p_.offset_nm;
    for (int n = 0; n < Harmonics; ++n) {
      d += p_.cos_nm.col(n) * cn + p_.sin_nm.col(n) * sn;
      const Scalar c_next = cn * c1 - sn * s1;
      sn = sn * c1 + cn * s1;
      cn = c_next;
    }
    return d;
  }
  Vector2 evaluate(Scalar phase) const noexcept { return (*this)(phase); }

 private:
  Parameters p_;
};

}  // namespace rlc
