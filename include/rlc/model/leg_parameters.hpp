// Parameters of the planar 2-DOF leg (hip, knee) of paper eq. (3): segment
// inertia from Winter's anthropometric table, passive joint elasticity E and
// viscous damping V. SI units: kg, m, kg·m², N·m/rad, N·m·s/rad, rad.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <string>
#include <string_view>

namespace rlc {

/// One rigid segment. `com_m` is measured from the proximal joint along the
/// segment axis; `inertia_com_kgm2` is about the COM, normal to the plane.
template <typename Scalar>
struct SegmentParameters {
  Scalar mass_kg = Scalar(1);
  Scalar length_m = Scalar(0.4);
  Scalar com_m = Scalar(0.2);
  Scalar inertia_com_kgm2 = Scalar(0.01);

  /// Throws ConfigError naming `<prefix>.<field>`.
  void validate(std::string_view prefix) const {
    const std::string p(prefix);
    require_positive(p + ".mass_kg", mass_kg);
    require_positive(p + ".length_m", length_m);
    require_in_range(p + ".com_m", com_m, Scalar(0), length_m);
    require_non_negative(p + ".inertia_com_kgm2", inertia_com_kgm2);
  }
};

/// Exponential end-of-range passive moments in the spirit of Riener & Edrich
/// (1999), per joint i (off by default):
///
///   M_pass,i(q) = k1·exp(−k2 (q − q_low)) − k3·exp(−k4 (q_high − q))
///
/// k1 = lower_gain_nm, k2 = lower_rate_per_rad, q_low = lower_angle_rad,
/// k3 = upper_gain_nm, k4 = upper_rate_per_rad, q_high = upper_angle_rad.
/// M_pass pushes the joint back into [q_low, q_high]; the model's E (left side
/// of eq. 3) adds −M_pass. Its potential is (k1/k2)e^(−k2(q−q_low)) +
/// (k3/k4)e^(−k4(q_high−q)). Exponents above kEndOfRangeMaxExponent continue
/// as a C¹ quadratic potential (linear torque) so the torque stays finite.
/// The default numbers are illustrative, not identified from data.
template <typename Scalar>
struct EndOfRangeParameters {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  bool enabled = false;
  Vector2 lower_angle_rad{deg_to_rad(Scalar(-30)), Scalar(0)};
  Vector2 upper_angle_rad{deg_to_rad(Scalar(120)), deg_to_rad(Scalar(120))};
  Vector2 lower_gain_nm{Scalar(2), Scalar(2)};
  Vector2 upper_gain_nm{Scalar(2), Scalar(2)};
  Vector2 lower_rate_per_rad{Scalar(10), Scalar(10)};
  Vector2 upper_rate_per_rad{Scalar(10), Scalar(10)};

  /// Throws ConfigError naming `end_of_range.FIELD[i]`. Only checked when
  /// enabled (then rates > 0, gains ≥ 0, lower < upper).
  void validate() const {
    if (!enabled) return;
    const auto fin = [](const std::string& f, Scalar v) { require_finite(f, v); };
    const auto pos = [](const std::string& f, Scalar v) { require_positive(f, v); };
    const auto nonneg = [](const std::string& f, Scalar v) { require_non_negative(f, v); };
    require_each("end_of_range.lower_angle_rad", lower_angle_rad, fin);
    require_each("end_of_range.upper_angle_rad", upper_angle_rad, fin);
    require_each("end_of_range.lower_gain_nm", lower_gain_nm, nonneg);
    require_each("end_of_range.upper_gain_nm", upper_gain_nm, nonneg);
    require_each("end_of_range.lower_rate_per_rad", lower_rate_per_rad, pos);
    require_each("end_of_range.upper_rate_per_rad", upper_rate_per_rad, pos);
    for (int i = 0; i < 2; ++i)
      if (!(upper_angle_rad[i] > lower_angle_rad[i]))
        detail::throw_config_error(detail::indexed("end_of_range.upper_angle_rad", i),
                                   upper_angle_rad[i], "must be > lower_angle_rad");
  }
};

/// Everything the leg model needs. Joint order [hip, knee]; `shank` is the
/// shank+foot segment (knee to ankle length, COM from the knee).
template <typename Scalar>
struct LegParameters {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;

  SegmentParameters<Scalar> thigh{};
  SegmentParameters<Scalar> shank{};
  Scalar gravity_m_s2 = Scalar(9.81);
  /// Linear passive stiffness about `neutral_angle_rad` (part of E, eq. 3).
  Vector2 stiffness_nm_rad{Scalar(5), Scalar(3)};
  Vector2 neutral_angle_rad{Scalar(0), Scalar(0)};
  /// Viscous joint damping, V = damping ⊙ θ̇ (eq. 3).
  Vector2 damping_nms_rad{Scalar(1), Scalar(0.5)};
  EndOfRangeParameters<Scalar> end_of_range{};

  /// Winter (2009) Table 4.1 fractions (see docs/anthropometry.md).
  struct Winter {
    static constexpr double kThighLength = 0.245, kThighMass = 0.100;
    static constexpr double kThighCom = 0.433, kThighGyration = 0.323;
    static constexpr double kShankLength = 0.246, kShankMass = 0.061;
    static constexpr double kShankCom = 0.606, kShankGyration = 0.416;
  };
  static constexpr double kMinHeightM = 1.0, kMaxHeightM = 2.5;
  static constexpr double kMinMassKg = 20.0, kMaxMassKg = 200.0;

  /// Segments from body height H (m) and mass M (kg) by Winter's table,
  /// I = m (ρL)²; passive terms of the default scenario (docs/design.md §5):
  /// stiffness hip 5, knee 3 N·m/rad about 0, damping hip 1.0, knee 0.5
  /// N·m·s/rad. Every field may be overridden afterwards. Throws ConfigError
  /// for height_m outside [1.0, 2.5] or mass_kg outside [20, 200].
  static LegParameters from_anthropometry(Scalar height_m, Scalar mass_kg) {
    require_in_range("height_m", height_m, Scalar(kMinHeightM), Scalar(kMaxHeightM));
    require_in_range("mass_kg", mass_kg, Scalar(kMinMassKg), Scalar(kMaxMassKg));
    LegParameters p;
    p.thigh = segment(height_m, mass_kg, Winter::kThighLength, Winter::kThighMass,
                      Winter::kThighCom, Winter::kThighGyration);
    p.shank = segment(height_m, mass_kg, Winter::kShankLength, Winter::kShankMass,
                      Winter::kShankCom, Winter::kShankGyration);
    return p;
  }

  /// The default patient: 1.75 m, 70 kg.
  static LegParameters default_scenario() { return from_anthropometry(Scalar(1.75), Scalar(70)); }

  /// Throws ConfigError naming the offending field.
  void validate() const {
    thigh.validate("thigh");
    shank.validate("shank");
    require_positive("gravity_m_s2", gravity_m_s2);
    const auto fin = [](const std::string& f, Scalar v) { require_finite(f, v); };
    const auto nonneg = [](const std::string& f, Scalar v) { require_non_negative(f, v); };
    require_each("stiffness_nm_rad", stiffness_nm_rad, nonneg);
    require_each("neutral_angle_rad", neutral_angle_rad, fin);
    require_each("damping_nms_rad", damping_nms_rad, nonneg);
    end_of_range.validate();
    // det M = (I1 + m1 c1²)·B + m2 L1²·I2 + m2² L1² c2² sin² q_knee (A, B as in
    // LegModel), written without cancellation. Its q-independent part vanishes
    // only for point-mass segments with the thigh COM on the hip.
    const Scalar a1 = thigh.inertia_com_kgm2 + thigh.mass_kg * thigh.com_m * thigh.com_m;
    const Scalar b = shank.inertia_com_kgm2 + shank.mass_kg * shank.com_m * shank.com_m;
    const Scalar a = a1 + shank.mass_kg * thigh.length_m * thigh.length_m;
    const Scalar det_min =
        a1 * b + shank.mass_kg * thigh.length_m * thigh.length_m * shank.inertia_com_kgm2;
    if (!(det_min > Scalar(1e-9) * a * b))
      detail::throw_config_error("thigh.inertia_com_kgm2", thigh.inertia_com_kgm2,
                                 "mass matrix would be singular (point-mass segments with the "
                                 "thigh COM on the hip)");
  }

 private:
  static SegmentParameters<Scalar> segment(Scalar h, Scalar m, double len_frac, double mass_frac,
                                           double com_frac, double gyration_frac) {
    SegmentParameters<Scalar> s;
    s.length_m = Scalar(len_frac) * h;
    s.mass_kg = Scalar(mass_frac) * m;
    s.com_m = Scalar(com_frac) * s.length_m;
    const Scalar rho_l = Scalar(gyration_frac) * s.length_m;
    s.inertia_com_kgm2 = s.mass_kg * rho_l * rho_l;
    return s;
  }
};

}  // namespace rlc
