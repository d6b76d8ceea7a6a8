// Helpers shared by the joint-space controllers (RLC, PD, computed torque):
// the input checks that decide a fault, the torque clip to ±τ_max and the end
// of a feedback update (finite τ, clip, status).
#pragma once

#include "rlc/control/types.hpp"
#include "rlc/core/math.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>

namespace rlc {

namespace detail {
/// Shared input checks of the controllers; kOk when the input is usable.
template <typename Scalar, int Dof>
[[nodiscard]] ControlStatus check_control_input(const ControlInput<Scalar, Dof>& in,
                                                Scalar max_dt_s,
                                                Scalar phase_rate_per_speed) noexcept {
  if (!(std::isfinite(in.phase) && std::isfinite(in.time_s) && in.time_s >= Scalar(0) &&
        std::isfinite(in.speed_factor) && in.speed_factor >= Scalar(0) &&
        in.position_rad.allFinite() && in.velocity_rad_s.allFinite()))
    return ControlStatus::kInvalidInput;
  if (!(std::isfinite(in.dt_s) && in.dt_s > Scalar(0) && in.dt_s <= max_dt_s))
    return ControlStatus::kInvalidStep;
  // More than one gait cycle in one period: not a control period.
  if (!(in.speed_factor * phase_rate_per_speed * in.dt_s <= Scalar(1)))
    return ControlStatus::kInvalidStep;
  return ControlStatus::kOk;
}

/// θ_d, θ̇_d, θ̈_d at the input's phase and speed for update(in), which then
/// runs update(in, reference). A non-finite or negative phase/speed gives the
/// reference at (0, 0): update refuses that input anyway, and a user's
/// trajectory need not accept NaN (it may index a table by phase).
template <class Trajectory, typename Scalar, int Dof>
auto reference_for(const Trajectory& trajectory, const ControlInput<Scalar, Dof>& in) noexcept {
  if (!(std::isfinite(in.phase) && std::isfinite(in.speed_factor) && in.speed_factor >= Scalar(0)))
    return trajectory.at_phase(Scalar(0), Scalar(0));
  return trajectory.at_phase(wrap_phase(in.phase), in.speed_factor);
}

/// Clips τ to ±τ_max in place; marks clipped joints.
template <typename Scalar, int Dof>
[[nodiscard]] bool saturate_torque(Eigen::Matrix<Scalar, Dof, 1>& tau,
                                   const Eigen::Matrix<Scalar, Dof, 1>& max,
                                   std::array<bool, Dof>& saturated) noexcept {
  bool any = false;
  for (int i = 0; i < Dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    saturated[k] = false;
    if (tau[i] > max[i]) {
      tau[i] = max[i];
      saturated[k] = true;
    } else if (tau[i] < -max[i]) {
      tau[i] = -max[i];
      saturated[k] = true;
    }
    any = any || saturated[k];
  }
  return any;
}

/// The common end of a feedback controller's update(): a non-finite τ is a
/// fault (zero torque, kInvalidInput); else τ clipped to ±τ_max, e_f recorded,
/// kSaturated when some joint was clipped.
template <typename Scalar, int Dof>
void finish_output(Eigen::Matrix<Scalar, Dof, 1> tau, const Eigen::Matrix<Scalar, Dof, 1>& e_f,
                   const Eigen::Matrix<Scalar, Dof, 1>& tau_max,
                   ControlOutput<Scalar, Dof>& out) noexcept {
  if (!tau.allFinite()) {
    out.status = ControlStatus::kInvalidInput;
    return;
  }
  const bool any_saturated = saturate_torque<Scalar, Dof>(tau, tau_max, out.saturated);
  out.torque_nm = tau;
  out.e_f_rad = e_f;
  out.status = any_saturated ? ControlStatus::kSaturated : ControlStatus::kOk;
}
}  // namespace detail

}  // namespace rlc
