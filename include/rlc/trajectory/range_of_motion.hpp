// Range-of-motion check of a periodic trajectory against joint limits.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"

#include <Eigen/Core>

namespace rlc {

/// Joint position limits (rad), [hip, knee] for the leg.
template <typename Scalar, int Dof>
struct JointLimits {
  Eigen::Matrix<Scalar, Dof, 1> lower_rad;
  Eigen::Matrix<Scalar, Dof, 1> upper_rad;
};

/// Human range of motion used by the robot (docs/design.md §2): hip −30°…120°
/// (flexion positive), knee flexion 0°…120°.
template <typename Scalar>
JointLimits<Scalar, kJointsPerLeg> human_leg_limits() {
  JointLimits<Scalar, kJointsPerLeg> l;
  l.lower_rad << deg_to_rad(Scalar(-30)), deg_to_rad(Scalar(0));
  l.upper_rad << deg_to_rad(Scalar(120)), deg_to_rad(Scalar(120));
  return l;
}

template <typename Scalar>
struct RangeViolation {
  Scalar phase{0};      ///< gait phase of the sample, [0, 1)
  int joint{-1};        ///< joint index
  Scalar value_rad{0};  ///< trajectory value there
  Scalar limit_rad{0};  ///< the limit it crosses
};

template <typename Scalar>
struct RangeCheck {
  bool within{true};
  RangeViolation<Scalar> first;  ///< earliest violation in phase (valid if !within)
  RangeViolation<Scalar> worst;  ///< largest excess over a limit (valid if !within)
  Scalar min_margin_rad{0};      ///< smallest distance to a limit; negative when outside
};

/// Samples one period at `samples` evenly spaced phases and reports whether
/// every joint stays inside [lower, upper]. With the default 3600 samples
/// (0.1 ms resolution of a 3 s gait) a band narrower than the sample spacing
/// can be missed; the margin tells how close the trajectory comes.
template <typename Scalar, int Dof, int Order>
RangeCheck<Scalar> check_range_of_motion(const JointTrajectory<Scalar, Dof, Order>& trajectory,
                                         const JointLimits<Scalar, Dof>& limits,
                                         int samples = 3600) {
  if (samples < 2) detail::throw_config_error("range_of_motion.samples", samples, "must be >= 2");
  for (int i = 0; i < Dof; ++i)
    if (!(limits.lower_rad[i] < limits.upper_rad[i]))
      detail::throw_config_error(detail::indexed("range_of_motion.lower_rad", i),
                                 limits.lower_rad[i], "must be below the upper limit");
  RangeCheck<Scalar> out;
  out.min_margin_rad = Eigen::NumTraits<Scalar>::highest();
  Scalar worst_excess = Scalar(0);
  for (int k = 0; k < samples; ++k) {
    const Scalar phase = Scalar(k) / Scalar(samples);
    const auto q = trajectory.at_phase(phase).position;
    for (int i = 0; i < Dof; ++i) {
      const Scalar below = limits.lower_rad[i] - q[i];
      const Scalar above = q[i] - limits.upper_rad[i];
      const Scalar excess = below > above ? below : above;
      const Scalar limit = below > above ? limits.lower_rad[i] : limits.upper_rad[i];
      if (-excess < out.min_margin_rad) out.min_margin_rad = -excess;
      if (excess > Scalar(0)) {
        const RangeViolation<Scalar> v{phase, i, q[i], limit};
        if (out.within) out.first = v;
        out.within = false;
        if (excess > worst_excess) {
          worst_excess = excess;
          out.worst = v;
        }
      }
    }
  }
  return out;
}

}  // namespace rlc
