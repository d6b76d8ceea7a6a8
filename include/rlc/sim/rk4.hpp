// Classic fixed-step 4th-order Runge–Kutta for a fixed-size Eigen state.
#pragma once

#include <Eigen/Core>

namespace rlc {

/// One RK4 step of ẋ = f(t, x) from (t, x) over dt (same time unit as f).
/// `f(t, x)` must return something convertible to State. Inputs held over the
/// step (e.g. a zero-order-hold torque) are captured in f by the caller.
/// noexcept as long as f is; allocation-free for fixed-size State.
template <class State, class F>
State rk4_step(const F& f, const State& x, typename State::Scalar t,
               typename State::Scalar dt) noexcept {
  using Scalar = typename State::Scalar;
  const Scalar half = dt * Scalar(0.5);
  const State k1 = f(t, x);
  const State k2 = f(t + half, State(x + half * k1));
  const State k3 = f(t + half, State(x + half * k2));
  const State k4 = f(t + dt, State(x + dt * k3));
  return State(x + (dt / Scalar(6)) * (k1 + Scalar(2) * (k2 + k3) + k4));
}

}  // namespace rlc
