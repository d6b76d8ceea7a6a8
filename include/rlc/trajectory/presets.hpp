// The paper's gait (Wang, Li & Zhang 2023, eqs. 1–2), converted from degrees
// to radians. Joint order [hip, knee]: the paper's eq. (2) is the hip, eq. (1)
// the knee; knee flexion positive, as in the paper's gait data (docs/design.md §2).
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"

namespace rlc::presets {

/// ω of eqs. (1)–(2), rad/s (T = 2π/ω ≈ 3.0006 s).
template <typename Scalar>
inline constexpr Scalar kPaperOmegaRadS = Scalar(2.094);

/// Eq. (2), hip, in degrees.
template <typename Scalar>
FourierSeries<Scalar, 8> paper_hip_deg() {
  return {Scalar(-5.081),
          {Scalar(-13.95), Scalar(-1.944), Scalar(1.96), Scalar(-0.2532), Scalar(-0.3967),
           Scalar(0.1376), Scalar(-0.08074), Scalar(-0.2824)},
          {Scalar(-4.602), Scalar(3.305), Scalar(0.5971), Scalar(-1.001), Scalar(-0.01045),
           Scalar(0.04932), Scalar(-0.05228), Scalar(-0.02406)}};
}

/// Eq. (1), knee, in degrees.
template <typename Scalar>
FourierSeries<Scalar, 8> paper_knee_deg() {
  return {Scalar(14.38),
          {Scalar(-7.089), Scalar(-8.119), Scalar(4.434), Scalar(0.02693), Scalar(0.3988),
           Scalar(0.4781), Scalar(-0.182), Scalar(-0.008469)},
          {Scalar(-16.19), Scalar(9.122), Scalar(3.721), Scalar(-0.842), Scalar(0.7564),
           Scalar(-0.146), Scalar(0.08417), Scalar(0.06557)}};
}

/// The paper's 2-joint, 8th-order gait in radians, [hip, knee].
template <typename Scalar>
JointTrajectory<Scalar, 2, 8> paper_gait() {
  const Scalar k = deg_to_rad(Scalar(1));
  return JointTrajectory<Scalar, 2, 8>(
      {paper_hip_deg<Scalar>().scaled(k), paper_knee_deg<Scalar>().scaled(k)},
      kPaperOmegaRadS<Scalar>);
}

}  // namespace rlc::presets
