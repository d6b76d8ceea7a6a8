// JointController: the seam between a joint-space controller and the loop that
// runs it (ControlLoop, simulate()). RepetitiveLearningController, PdController
// and ComputedTorqueController satisfy it; a new controller needs only this
// contract (and one registration line for scenarios, scenario/controllers.hpp).
//
//   update(clock, θ, θ̇, dt)   one control period at its start (noexcept, no
//                              allocation) → ControlOutput: torque to hold over
//                              dt and a ControlStatus (is_fault → safe torque 0)
//   update(in, reference)      the same with trajectory().at_phase() already
//                              evaluated by the caller (ControlLoop does it once
//                              per period for the supervisor and the controller)
//   trajectory()               the reference: omega_rad_s() sets the gait clock,
//                              at_phase(φ, speed) the point the controller tracks
//   set_learning_frozen(bool)  how a supervisor's freeze_learning is applied
//                              (a controller that learns nothing ignores it)
#pragma once

#include "rlc/control/types.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <concepts>

namespace rlc {

namespace detail {
template <typename C>
using controller_scalar_t = typename C::Vector::Scalar;
template <typename C>
inline constexpr int controller_dof_v = static_cast<int>(C::Vector::RowsAtCompileTime);
}  // namespace detail

template <typename C>
concept JointController = requires {
  typename C::Vector;
}
&&requires(C& c, const C& cc, const GaitPhaseClock<detail::controller_scalar_t<C>>& clock,
           const ControlInput<detail::controller_scalar_t<C>, detail::controller_dof_v<C>>& in,
           const typename C::Vector& q, detail::controller_scalar_t<C> x, bool frozen) {
  { c.update(clock, q, q, x) }
  noexcept
      ->std::same_as<ControlOutput<detail::controller_scalar_t<C>, detail::controller_dof_v<C>>>;
  { c.update(in) }
  noexcept
      ->std::same_as<ControlOutput<detail::controller_scalar_t<C>, detail::controller_dof_v<C>>>;
  { c.update(in, cc.trajectory().at_phase(x, x)) }
  noexcept
      ->std::same_as<ControlOutput<detail::controller_scalar_t<C>, detail::controller_dof_v<C>>>;
  { cc.trajectory().omega_rad_s() } -> std::convertible_to<detail::controller_scalar_t<C>>;
  { cc.trajectory().at_phase(x, x).position } -> std::convertible_to<typename C::Vector>;
  { c.set_learning_frozen(frozen) }
  noexcept;
};

}  // namespace rlc
