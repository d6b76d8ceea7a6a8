// The simulated leg: the 2-DOF model (eq. 3) under the periodic disturbance
// D(φ), integrated by RK4, with the gait clock that carries the true phase.
// One plant for simulate() and the stand-in S7 PLC, so that the two integrate
// the leg the same way.
#pragma once

#include "rlc/model/leg_model.hpp"
#include "rlc/sim/rk4.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <concepts>

namespace rlc {

/// What a closed loop needs of a leg plant, whatever integrates it (RK4 here,
/// MuJoCo in rlc/mujoco/): the joint state [hip, knee] (rad, rad/s), the leg
/// model whose passive terms it applies, and a way to put it in a state.
template <typename P>
concept LegPlant = requires(P& p, const P& cp, const typename P::Vector2& v) {
  { cp.position_rad() } -> std::convertible_to<typename P::Vector2>;
  { cp.velocity_rad_s() } -> std::convertible_to<typename P::Vector2>;
  cp.leg();
  p.set_state(v, v);
};

namespace detail {
/// Calls a disturbance the caller owns (simulate() takes it by reference).
template <class Disturbance>
struct DisturbanceRef {
  const Disturbance* d;
  template <typename Scalar>
  auto operator()(Scalar phase) const noexcept(noexcept((*d)(phase))) {
    return (*d)(phase);
  }
};
}  // namespace detail

/// Leg (eq. 3) + D(φ) + RK4 + the true gait phase clock. step() integrates
/// one step with a torque given per RK4 stage (zero-order hold or not, the
/// caller decides) and advances the clock; D is evaluated at the stage's
/// phase φ0 + rate·s and multiplied by disturbance_scale().
template <typename Scalar, class Disturbance>
class RigidLegPlant {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using State = typename LegModel<Scalar>::State;

  RigidLegPlant(const LegModel<Scalar>& leg, const Disturbance& disturbance,
                const GaitPhaseClock<Scalar>& clock)
      : leg_(leg), disturbance_(disturbance), clock_(clock) {}

  /// One RK4 step of length h (s): `torque_at(x_stage)` is the applied joint
  /// torque (N·m) at each stage's state. noexcept, allocation-free. Returns
  /// the clock's status (not kOk only for h ≤ 0 or past 2^53 cycles).
  template <class TorqueAt>
  [[nodiscard]] ClockStatus step(const TorqueAt& torque_at, Scalar h) noexcept {
    const Scalar phase0 = clock_.phase();
    const Scalar rate = clock_.phase_rate_hz();
    const auto f = [&](Scalar s, const State& xs) noexcept {
      return leg_.state_derivative(
          xs, torque_at(xs) - disturbance_scale_ * disturbance_(phase0 + rate * s));
    };
    x_ = rk4_step(f, x_, Scalar(0), h);
    return clock_.advance(h);
  }

  /// One step with τ held over it (zero-order hold).
  [[nodiscard]] ClockStatus step_held(const Vector2& tau_nm, Scalar h) noexcept {
    return step([&](const State&) noexcept -> const Vector2& { return tau_nm; }, h);
  }

  void set_state(const Vector2& q_rad, const Vector2& dq_rad_s) noexcept { x_ << q_rad, dq_rad_s; }
  /// True state [θ, θ̇] (rad, rad/s).
  const State& state() const noexcept { return x_; }
  Vector2 position_rad() const noexcept { return x_.template head<2>(); }
  Vector2 velocity_rad_s() const noexcept { return x_.template tail<2>(); }
  const LegModel<Scalar>& leg() const noexcept { return leg_; }
  /// The true gait phase clock (a speed change is made on it).
  GaitPhaseClock<Scalar>& clock() noexcept { return clock_; }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_; }
  /// D(φ) of the plant is multiplied by `scale` (1 = nominal).
  void set_disturbance_scale(Scalar scale) noexcept { disturbance_scale_ = scale; }
  Scalar disturbance_scale() const noexcept { return disturbance_scale_; }

 private:
  LegModel<Scalar> leg_;
  Disturbance disturbance_;
  GaitPhaseClock<Scalar> clock_;
  State x_{State::Zero()};
  Scalar disturbance_scale_{1};
};

}  // namespace rlc
