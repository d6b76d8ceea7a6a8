// Planar 2-DOF leg (hip fixed, as in the harness), paper eq. (3):
//
//   M(θ)θ̈ + C(θ,θ̇)θ̇ + G(θ) + E(θ) + V(θ̇) + D = τ
//
// Kinematic convention (shared with the ropes and MuJoCo): sagittal plane, x
// forward, y up, gravity −y, hip at the origin. q = [q_hip, q_knee]; the thigh
// angle is measured from the downward vertical, positive forward; the knee is
// relative, so the shank's absolute angle is q_hip − q_knee:
//   knee  = L1 (sin q_hip, −cos q_hip)
//   ankle = knee + L2 (sin(q_hip − q_knee), −cos(q_hip − q_knee))
//
// With A = I1 + m1 c1² + m2 L1², B = I2 + m2 c2², h = m2 L1 c2 (c_i COM
// distances from the proximal joint):
//   M = [A + B + 2h cos q_knee, −(B + h cos q_knee); −(B + h cos q_knee), B]
// C from the Christoffel symbols (so Ṁ − 2C is skew), with s = h sin q_knee:
//   C = [−s q̇_knee, s (q̇_knee − q̇_hip); s q̇_hip, 0]
//   G = g [(m1 c1 + m2 L1) sin q_hip + m2 c2 sin(q_hip − q_knee); −m2 c2 sin(q_hip − q_knee)]
// All calls after construction are noexcept and allocation-free.
#pragma once

#include "rlc/model/leg_parameters.hpp"

#include <Eigen/Core>

#include <cmath>

namespace rlc {

template <typename Scalar>
class LegModel {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  /// Plant state x = [q_hip, q_knee, q̇_hip, q̇_knee] (rad, rad/s).
  using State = Eigen::Matrix<Scalar, 4, 1>;

  /// Exponents of the end-of-range terms beyond this continue linearly.
  static constexpr Scalar kEndOfRangeMaxExponent = Scalar(30);

  /// Validates `params` (throws ConfigError naming the field).
  explicit LegModel(const LegParameters<Scalar>& params) : p_(params) {
    p_.validate();
    const auto& t = p_.thigh;
    const auto& s = p_.shank;
    a_ = t.inertia_com_kgm2 + t.mass_kg * t.com_m * t.com_m + s.mass_kg * t.length_m * t.length_m;
    b_ = s.inertia_com_kgm2 + s.mass_kg * s.com_m * s.com_m;
    h_ = s.mass_kg * t.length_m * s.com_m;
    g1_ = p_.gravity_m_s2 * (t.mass_kg * t.com_m + s.mass_kg * t.length_m);
    g2_ = p_.gravity_m_s2 * s.mass_kg * s.com_m;
  }

  const LegParameters<Scalar>& parameters() const noexcept { return p_; }

  /// Switch the elastic term E (linear + end-of-range) and the viscous term V.
  void set_elastic_enabled(bool on) noexcept { elastic_on_ = on; }
  void set_viscous_enabled(bool on) noexcept { viscous_on_ = on; }
  bool elastic_enabled() const noexcept { return elastic_on_; }
  bool viscous_enabled() const noexcept { return viscous_on_; }

  /// M(θ), kg·m², symmetric positive definite.
  Matrix2 mass_matrix(const Vector2& q) const noexcept { return mass_matrix(trig(q)); }

  /// C(θ, θ̇) from the Christoffel symbols of M: Ṁ − 2C is skew-symmetric.
  Matrix2 coriolis_matrix(const Vector2& q, const Vector2& dq) const noexcept {
    return coriolis_matrix(trig(q), dq);
  }

  /// G(θ) = ∂U_g/∂θ, N·m.
  Vector2 gravity(const Vector2& q) const noexcept { return gravity(trig(q)); }

  /// E(θ) = ∂U_e/∂θ, N·m: linear stiffness about neutral plus the optional
  /// end-of-range terms. Zero when the elastic term is switched off.
  Vector2 elastic(const Vector2& q) const noexcept {
    Vector2 e = Vector2::Zero();
    if (!elastic_on_) return e;
    for (int i = 0; i < 2; ++i) {
      e[i] = p_.stiffness_nm_rad[i] * (q[i] - p_.neutral_angle_rad[i]);
      if (p_.end_of_range.enabled) {
        const auto& r = p_.end_of_range;
        e[i] -=
            r.lower_gain_nm[i] * exp_c1(-r.lower_rate_per_rad[i] * (q[i] - r.lower_angle_rad[i]));
        e[i] +=
            r.upper_gain_nm[i] * exp_c1(-r.upper_rate_per_rad[i] * (r.upper_angle_rad[i] - q[i]));
      }
    }
    return e;
  }

  /// V(θ̇) = damping ⊙ θ̇, N·m. Zero when switched off.
  Vector2 viscous(const Vector2& dq) const noexcept {
    if (!viscous_on_) return Vector2::Zero();
    return p_.damping_nms_rad.cwiseProduct(dq);
  }

  /// τ = M θ̈ + C θ̇ + G + E + V (eq. 3 without D), N·m.
  Vector2 inverse_dynamics(const Vector2& q, const Vector2& dq, const Vector2& ddq) const noexcept {
    return mass_matrix(q) * ddq + bias(q, dq);
  }

  /// C θ̇ + G + E + V, N·m.
  Vector2 bias(const Vector2& q, const Vector2& dq) const noexcept { return bias(trig(q), q, dq); }

  /// θ̈ solving M θ̈ = τ − C θ̇ − G − E − V, rad/s². Pass τ − D to include a
  /// disturbance. 2×2 solve by the adjugate (M is SPD by construction). One
  /// sin/cos pair per joint serves M, C and G.
  Vector2 forward_dynamics(const Vector2& q, const Vector2& dq, const Vector2& tau) const noexcept {
    const Trig t = trig(q);
    const Matrix2 m = mass_matrix(t);
    const Vector2 r = tau - bias(t, q, dq);
    const Scalar det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    return Vector2(m(1, 1) * r[0] - m(0, 1) * r[1], m(0, 0) * r[1] - m(1, 0) * r[0]) / det;
  }

  /// ẋ = [θ̇, θ̈] for the state x = [θ, θ̇] under joint torque τ (N·m); the
  /// right-hand side for rk4_step with τ held over the step.
  State state_derivative(const State& x, const Vector2& tau) const noexcept {
    const Vector2 q = x.template head<2>();
    const Vector2 dq = x.template tail<2>();
    State dx;
    dx.template head<2>() = dq;
    dx.template tail<2>() = forward_dynamics(q, dq, tau);
    return dx;
  }

  /// ½ θ̇ᵀ M θ̇, J.
  Scalar kinetic_energy(const Vector2& q, const Vector2& dq) const noexcept {
    return Scalar(0.5) * dq.dot(mass_matrix(q) * dq);
  }

  /// Gravitational potential m g y summed over the COMs (zero at the hip
  /// height), J.
  Scalar gravitational_energy(const Vector2& q) const noexcept {
    return -g1_ * std::cos(q[0]) - g2_ * std::cos(q[0] - q[1]);
  }

  /// Potential of E (zero when the elastic term is switched off), J.
  Scalar elastic_energy(const Vector2& q) const noexcept {
    if (!elastic_on_) return Scalar(0);
    Scalar u = Scalar(0);
    for (int i = 0; i < 2; ++i) {
      const Scalar d = q[i] - p_.neutral_angle_rad[i];
      u += Scalar(0.5) * p_.stiffness_nm_rad[i] * d * d;
      if (p_.end_of_range.enabled) {
        const auto& r = p_.end_of_range;
        u += r.lower_gain_nm[i] / r.lower_rate_per_rad[i] *
             exp_c1_integral(-r.lower_rate_per_rad[i] * (q[i] - r.lower_angle_rad[i]));
        u += r.upper_gain_nm[i] / r.upper_rate_per_rad[i] *
             exp_c1_integral(-r.upper_rate_per_rad[i] * (r.upper_angle_rad[i] - q[i]));
      }
    }
    return u;
  }

  /// Gravitational plus elastic potential, J.
  Scalar potential_energy(const Vector2& q) const noexcept {
    return gravitational_energy(q) + elastic_energy(q);
  }

  /// Kinetic plus potential energy, J (conserved when V, D, τ are zero).
  Scalar total_energy(const Vector2& q, const Vector2& dq) const noexcept {
    return kinetic_energy(q, dq) + potential_energy(q);
  }

  /// Knee position in the hip frame (x forward, y up), m.
  Vector2 knee_position(const Vector2& q) const noexcept {
    return point_on_thigh(q, p_.thigh.length_m);
  }

  /// Ankle position in the hip frame, m.
  Vector2 ankle_position(const Vector2& q) const noexcept {
    return point_on_shank(q, p_.shank.length_m);
  }

  /// Point at distance `s_m` from the hip along the thigh axis, m.
  Vector2 point_on_thigh(const Vector2& q, Scalar s_m) const noexcept {
    return Vector2(s_m * std::sin(q[0]), -s_m * std::cos(q[0]));
  }

  /// Point at distance `s_m` from the knee along the shank axis, m.
  Vector2 point_on_shank(const Vector2& q, Scalar s_m) const noexcept {
    const Scalar a = q[0] - q[1];
    return knee_position(q) + Vector2(s_m * std::sin(a), -s_m * std::cos(a));
  }

  /// ∂p/∂q (2×2) of point_on_thigh.
  Matrix2 point_on_thigh_jacobian(const Vector2& q, Scalar s_m) const noexcept {
    Matrix2 j;
    j << s_m * std::cos(q[0]), Scalar(0), s_m * std::sin(q[0]), Scalar(0);
    return j;
  }

  /// ∂p/∂q (2×2) of point_on_shank.
  Matrix2 point_on_shank_jacobian(const Vector2& q, Scalar s_m) const noexcept {
    const Scalar l1 = p_.thigh.length_m;
    const Scalar a = q[0] - q[1];
    const Scalar ca = s_m * std::cos(a), sa = s_m * std::sin(a);
    Matrix2 j;
    j << l1 * std::cos(q[0]) + ca, -ca, l1 * std::sin(q[0]) + sa, -sa;
    return j;
  }

  /// COM positions of the thigh and of the shank+foot, m.
  Vector2 thigh_com_position(const Vector2& q) const noexcept {
    return point_on_thigh(q, p_.thigh.com_m);
  }
  Vector2 shank_com_position(const Vector2& q) const noexcept {
    return point_on_shank(q, p_.shank.com_m);
  }

 private:
  // sin and cos of both joint angles, and sin(q_hip − q_knee) from them.
  struct Trig {
    Scalar s1, c1, s2, c2, s12;
  };
  static Trig trig(const Vector2& q) noexcept {
    Trig t;
    t.s1 = std::sin(q[0]);
    t.c1 = std::cos(q[0]);
    t.s2 = std::sin(q[1]);
    t.c2 = std::cos(q[1]);
    t.s12 = t.s1 * t.c2 - t.c1 * t.s2;
    return t;
  }

  Matrix2 mass_matrix(const Trig& t) const noexcept {
    const Scalar hc = h_ * t.c2;
    Matrix2 m;
    m(0, 0) = a_ + b_ + Scalar(2) * hc;
    m(0, 1) = -(b_ + hc);
    m(1, 0) = m(0, 1);
    m(1, 1) = b_;
    return m;
  }

  Vector2 gravity(const Trig& t) const noexcept {
    return Vector2(g1_ * t.s1 + g2_ * t.s12, -g2_ * t.s12);
  }

  Matrix2 coriolis_matrix(const Trig& t, const Vector2& dq) const noexcept {
    const Scalar s = h_ * t.s2;
    Matrix2 c;
    c(0, 0) = -s * dq[1];
    c(0, 1) = s * (dq[1] - dq[0]);
    c(1, 0) = s * dq[0];
    c(1, 1) = Scalar(0);
    return c;
  }

  Vector2 bias(const Trig& t, const Vector2& q, const Vector2& dq) const noexcept {
    return coriolis_matrix(t, dq) * dq + gravity(t) + elastic(q) + viscous(dq);
  }

  // exp(x), continued linearly above kEndOfRangeMaxExponent (C¹).
  static Scalar exp_c1(Scalar x) noexcept {
    constexpr Scalar xm = kEndOfRangeMaxExponent;
    if (x <= xm) return std::exp(x);
    return std::exp(xm) * (Scalar(1) + (x - xm));
  }
  // ∫ exp_c1 with the constant chosen so that it equals exp(x) below the cap.
  static Scalar exp_c1_integral(Scalar x) noexcept {
    constexpr Scalar xm = kEndOfRangeMaxExponent;
    if (x <= xm) return std::exp(x);
    const Scalar d = x - xm;
    return std::exp(xm) * (Scalar(1) + d + Scalar(0.5) * d * d);
  }

  LegParameters<Scalar> p_;
  Scalar a_{}, b_{}, h_{}, g1_{}, g2_{};
  bool elastic_on_ = true;
  bool viscous_on_ = true;
};

}  // namespace rlc
