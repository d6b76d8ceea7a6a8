// JointController: the seam between a joint-space controller and the loop that
// runs it (ControlLoop, simulate()). RepetitiveLearningController, PdController
// and ComputedTorqueController satisfy it; a new controller needs only this
// contract (and one registration line for scenarios, scenario/controllers.hpp).
//
//   update(clock, θ, θ̇, dt)   one control period at its start (noexcept, no
//                              allocation) → ControlOutput: torque to hold over
//                              dt and a ControlStatus (is_fault → safe torque 0)
//   trajectory()               the reference: omega_rad_s() sets the gait clock,
//                              at_phase(φ, speed) gives the loop θ_d for the
//                              supervisor (the controller tracks the same point)
//   set_learning_frozen(bool)  how a supervisor's freeze_learning is applied
//                              (a controller that learns nothing ignores it)
#pragma once

#include "rlc/control/types.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <concepts>

namespace rlc {

template <typename C>
concept JointController = requires {
  typename C::Vector;
}
&&requires(C& c, const C& cc, const GaitPhaseClock<typename C::Vector::Scalar>& clock,
           const typename C::Vector& q, typename C::Vector::Scalar x, bool frozen) {
  { c.update(clock, q, q, x) }
  noexcept->std::same_as<ControlOutput<typename C::Vector::Scalar, C::Vector::RowsAtCompileTime>>;
  { c.update(ControlInput<typename C::Vector::Scalar, C::Vector::RowsAtCompileTime>{}) }
  noexcept->std::same_as<ControlOutput<typename C::Vector::Scalar, C::Vector::RowsAtCompileTime>>;
  { cc.trajectory().omega_rad_s() } -> std::convertible_to<typename C::Vector::Scalar>;
  { cc.trajectory().at_phase(x, x).position } -> std::convertible_to<typename C::Vector>;
  { c.set_learning_frozen(frozen) }
  noexcept;
};

}  // namespace rlc
