// Independent oracle for the leg tests, in double: forward kinematics written
// straight from the convention of the common rules, and the Lagrangian
// quantities (kinetic and potential energy) from the segment COM motion.
// Nothing here calls the model under test.
#pragma once

#include <rlc/model/leg_parameters.hpp>

#include <Eigen/Core>

#include <cmath>

namespace rlc::test {

struct ReferenceLeg {
  double m1, L1, c1, I1, m2, L2, c2, I2, g;

  template <typename S>
  static ReferenceLeg from(const rlc::LegParameters<S>& p) {
    return {double(p.thigh.mass_kg), double(p.thigh.length_m),
            double(p.thigh.com_m),   double(p.thigh.inertia_com_kgm2),
            double(p.shank.mass_kg), double(p.shank.length_m),
            double(p.shank.com_m),   double(p.shank.inertia_com_kgm2),
            double(p.gravity_m_s2)};
  }

  // knee = L1 (sin q_hip, −cos q_hip); shank absolute angle q_hip − q_knee.
  Eigen::Vector2d knee(const Eigen::Vector2d& q) const {
    return L1 * Eigen::Vector2d(std::sin(q[0]), -std::cos(q[0]));
  }
  Eigen::Vector2d ankle(const Eigen::Vector2d& q) const {
    const double a = q[0] - q[1];
    return knee(q) + L2 * Eigen::Vector2d(std::sin(a), -std::cos(a));
  }
  Eigen::Vector2d com1(const Eigen::Vector2d& q) const { return knee(q) * (c1 / L1); }
  Eigen::Vector2d com2(const Eigen::Vector2d& q) const {
    return knee(q) + (ankle(q) - knee(q)) * (c2 / L2);
  }
  // Absolute segment angles recovered from the point positions (atan2), so
  // the rotational energy does not reuse the relative-angle formula.
  static double angle_of(const Eigen::Vector2d& d) { return std::atan2(d.x(), -d.y()); }
  double thigh_angle(const Eigen::Vector2d& q) const { return angle_of(knee(q)); }
  double shank_angle(const Eigen::Vector2d& q) const { return angle_of(ankle(q) - knee(q)); }

  // KE from COM velocities and angular velocities, both by central finite
  // differences of the positions along q̇ (a time step of ±h).
  double kinetic_energy(const Eigen::Vector2d& q, const Eigen::Vector2d& dq) const {
    const double h = 1e-5;
    const Eigen::Vector2d qp = q + h * dq, qm = q - h * dq;
    const Eigen::Vector2d v1 = (com1(qp) - com1(qm)) / (2 * h);
    const Eigen::Vector2d v2 = (com2(qp) - com2(qm)) / (2 * h);
    const double w1 = wrap(thigh_angle(qp) - thigh_angle(qm)) / (2 * h);
    const double w2 = wrap(shank_angle(qp) - shank_angle(qm)) / (2 * h);
    return 0.5 * (m1 * v1.squaredNorm() + m2 * v2.squaredNorm() + I1 * w1 * w1 + I2 * w2 * w2);
  }

  // M by polarisation of the quadratic form KE(q, ·).
  Eigen::Matrix2d mass_matrix(const Eigen::Vector2d& q) const {
    const Eigen::Vector2d e0(1, 0), e1(0, 1);
    Eigen::Matrix2d m;
    m(0, 0) = 2 * kinetic_energy(q, e0);
    m(1, 1) = 2 * kinetic_energy(q, e1);
    m(0, 1) = kinetic_energy(q, e0 + e1) - 0.5 * (m(0, 0) + m(1, 1));
    m(1, 0) = m(0, 1);
    return m;
  }

  // Gravitational potential Σ m g y_com (y up).
  double gravitational_energy(const Eigen::Vector2d& q) const {
    return g * (m1 * com1(q).y() + m2 * com2(q).y());
  }

  static double wrap(double a) {
    const double pi = 3.14159265358979323846;
    while (a > pi) a -= 2 * pi;
    while (a < -pi) a += 2 * pi;
    return a;
  }
};

}  // namespace rlc::test
