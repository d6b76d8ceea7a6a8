// Tracking errors and the reference signals — paper eqs. (4)–(7), Λ diagonal:
//   e_f = θ − θ_e,  ė_f = θ̇ − θ̇_e,  θ̇_r = θ̇_e − Λ e_f,  θ̈_r = θ̈_e − Λ ė_f,
//   e_s = θ̇ − θ̇_r = ė_f + Λ e_f.
#pragma once

#include "rlc/trajectory/joint_trajectory.hpp"

#include <Eigen/Core>

namespace rlc {

template <typename Scalar, int Dof>
struct TrackingErrors {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  Vector e_f;        ///< position error (rad)
  Vector de_f;       ///< velocity error (rad/s)
  Vector dtheta_r;   ///< reference velocity θ̇_r (rad/s)
  Vector ddtheta_r;  ///< reference acceleration θ̈_r (rad/s²)
  Vector e_s;        ///< sliding variable (rad/s)
};

/// Eqs. (4)–(7) from measured θ (rad), θ̇ (rad/s), the desired point and the
/// diagonal of Λ (1/s).
template <typename Scalar, int Dof>
TrackingErrors<Scalar, Dof> compute_tracking_errors(
    const Eigen::Matrix<Scalar, Dof, 1>& position_rad,
    const Eigen::Matrix<Scalar, Dof, 1>& velocity_rad_s,
    const TrajectoryPoint<Scalar, Dof>& desired,
    const Eigen::Matrix<Scalar, Dof, 1>& lambda) noexcept {
  TrackingErrors<Scalar, Dof> e;
  e.e_f = position_rad - desired.position;
  e.de_f = velocity_rad_s - desired.velocity;
  e.dtheta_r = desired.velocity - lambda.cwiseProduct(e.e_f);
  e.ddtheta_r = desired.acceleration - lambda.cwiseProduct(e.de_f);
  e.e_s = e.de_f + lambda.cwiseProduct(e.e_f);
  return e;
}

}  // namespace rlc
