// Soft start and soft stop: from the patient's resting posture into the gait
// and back without a step in the reference or in the torque.
//
// A GaitTransition holds the ramp progress s ∈ [0, 1] (0: resting, 1: walking)
// and advances it once a period at ṡ = ±1/ramp_s. SoftStartTrajectory wraps
// the gait θ_g(φ) and blends it with the resting posture q_r by the quintic
// smoothstep β(s) = s³(10 − 15s + 6s²) (β, β′, β″ vanish at s = 0 and s = 1):
//
//   θ_d   = q_r + β Δ,                  Δ = θ_g(φ) − q_r
//   θ̇_d   = β Δ̇ + β′ṡ Δ
//   θ̈_d   = β Δ̈ + 2β′ṡ Δ̇ + β″ṡ² Δ
//   θ⃛_d   = β Δ⃛ + 3β′ṡ Δ̈ + 3β″ṡ² Δ̇ + β‴ṡ³ Δ
//
// (time derivatives of Δ from the gait at the clock's speed). At s = 0 the
// reference is the resting posture at rest; at s = 1 it is the gait with its
// own velocity and acceleration: no step at either end. The controller's
// guidance (the learned feed-forward D̂ and the robust term) is ramped with
// the same β, so what was learned fades in and out smoothly too.
//
// The wrapper is a PhaseTrajectory (control/types.hpp): pass it to the
// controller as its trajectory. It reads the resting posture and the
// transition through pointers, so that their owner (a TherapySession) can set
// the resting posture to the measured one when a ramp begins: both must
// outlive every copy of the wrapper (the controller keeps a copy). The phase
// clock keeps running at rest; the gait phase at which the ramp starts is
// wherever the clock is.
//
// Learning while ramping: the leg is not on the periodic gait, so what it
// would learn is not the periodic disturbance. sync() freezes both learning
// laws unless walking (s = 1) and the caller allows learning (e.g. no fault).
#pragma once

#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <string_view>

namespace rlc {

enum class GaitMode : std::uint8_t {
  kResting = 0,  ///< s = 0: hold the resting posture
  kStarting,     ///< s rising: ramping into the gait
  kWalking,      ///< s = 1: on the gait
  kStopping,     ///< s falling: ramping back to rest
};

[[nodiscard]] constexpr std::string_view to_string(GaitMode s) noexcept {
  switch (s) {
    case GaitMode::kResting:
      return "resting";
    case GaitMode::kStarting:
      return "starting";
    case GaitMode::kWalking:
      return "walking";
    case GaitMode::kStopping:
      return "stopping";
  }
  return "unknown";
}

/// Quintic smoothstep β(s) and its derivatives with respect to s (s clamped to [0, 1]).
template <typename Scalar>
struct SmoothStep {
  Scalar value, d1, d2, d3;
  static SmoothStep at(Scalar s) noexcept {
    s = s < Scalar(0) ? Scalar(0) : (s > Scalar(1) ? Scalar(1) : s);
    const Scalar u = Scalar(1) - s;
    return {s * s * s * (Scalar(10) - Scalar(15) * s + Scalar(6) * s * s),
            Scalar(30) * s * s * u * u, Scalar(60) * s * u * (Scalar(1) - Scalar(2) * s),
            Scalar(60) * (Scalar(1) - Scalar(6) * s + Scalar(6) * s * s)};
  }
  /// max β′ = β′(1/2) = 15/8.
  static constexpr Scalar kMaxSlope = Scalar(15) / Scalar(8);
};

template <typename Scalar>
class GaitTransition {
 public:
  /// `ramp_s` > 0: duration of a full ramp (s). `walking_guidance` ∈ [0, 1]:
  /// guidance once on the gait. Throws ConfigError naming the field.
  explicit GaitTransition(Scalar ramp_s, Scalar walking_guidance = Scalar(1))
      : ramp_s_(ramp_s), walking_guidance_(walking_guidance) {
    require_positive("soft_start.ramp_s", ramp_s);
    require_in_range("soft_start.walking_guidance", walking_guidance, Scalar(0), Scalar(1));
  }

  /// Begin ramping into the gait (from rest, or reversing a soft stop). False
  /// (nothing changes) when already starting or walking.
  bool start() noexcept {
    if (mode_ == GaitMode::kStarting || mode_ == GaitMode::kWalking) return false;
    mode_ = GaitMode::kStarting;
    return true;
  }
  /// Begin ramping back to rest (from walking, or reversing a soft start:
  /// the position stays continuous, the blend's velocity term changes sign).
  bool stop() noexcept {
    if (mode_ == GaitMode::kStopping || mode_ == GaitMode::kResting) return false;
    mode_ = GaitMode::kStopping;
    return true;
  }
  /// Advance the ramp by one period; ends exactly at s = 0 or 1.
  /// kInvalidStep (ramp unchanged) for a dt that is not finite or not > 0.
  [[nodiscard]] ClockStatus advance(Scalar dt_s) noexcept {
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return ClockStatus::kInvalidStep;
    if (mode_ == GaitMode::kStarting) {
      s_ += dt_s / ramp_s_;
      if (s_ >= Scalar(1)) {
        s_ = Scalar(1);
        mode_ = GaitMode::kWalking;
      }
    } else if (mode_ == GaitMode::kStopping) {
      s_ -= dt_s / ramp_s_;
      if (s_ <= Scalar(0)) {
        s_ = Scalar(0);
        mode_ = GaitMode::kResting;
      }
    }
    return ClockStatus::kOk;
  }
  /// Jump to walking (s = 1), e.g. a simulation that starts on the gait.
  void set_walking() noexcept {
    s_ = Scalar(1);
    mode_ = GaitMode::kWalking;
  }
  /// Back to resting (s = 0) at once — only when the leg is at rest.
  void set_resting() noexcept {
    s_ = Scalar(0);
    mode_ = GaitMode::kResting;
  }

  GaitMode mode() const noexcept { return mode_; }
  Scalar progress() const noexcept { return s_; }
  /// ds/dt (1/s): +1/ramp_s starting, −1/ramp_s stopping, else 0.
  Scalar rate_per_s() const noexcept {
    return mode_ == GaitMode::kStarting
               ? Scalar(1) / ramp_s_
               : (mode_ == GaitMode::kStopping ? Scalar(-1) / ramp_s_ : Scalar(0));
  }
  Scalar ramp_s() const noexcept { return ramp_s_; }
  /// Guidance once on the gait, ∈ [0, 1]; false (nothing changes) otherwise.
  [[nodiscard]] bool set_walking_guidance(Scalar g) noexcept {
    if (!(g >= Scalar(0) && g <= Scalar(1))) return false;
    walking_guidance_ = g;
    return true;
  }
  Scalar walking_guidance() const noexcept { return walking_guidance_; }
  /// β(s).
  Scalar blend() const noexcept { return SmoothStep<Scalar>::at(s_).value; }
  /// Guidance g = β(s) · walking_guidance.
  Scalar guidance() const noexcept { return blend() * walking_guidance_; }

  /// Sets the controller's guidance to guidance() (a controller without
  /// guidance, e.g. PD, has none); freezes learning unless walking and
  /// `learning_allowed`, else resumes it. noexcept.
  template <typename Controller>
  void sync(Controller& controller, bool learning_allowed = true) const noexcept {
    if constexpr (requires { controller.set_guidance(Scalar(0)); })
      (void)controller.set_guidance(guidance());
    controller.set_learning_frozen(!(mode_ == GaitMode::kWalking && learning_allowed));
  }

 private:
  Scalar ramp_s_;
  Scalar walking_guidance_;
  Scalar s_{0};
  GaitMode mode_{GaitMode::kResting};
};

/// θ_d and its derivatives of the blend (file comment) for the gait point `g`,
/// the resting posture `rest` and the transition's progress and rate.
template <typename Scalar, typename GaitPoint, typename Vector>
TrajectoryPoint<Scalar, static_cast<int>(Vector::RowsAtCompileTime)> soft_start_blend(
    const GaitPoint& g, const Vector& rest, const GaitTransition<Scalar>& transition) noexcept {
  const Scalar sd = transition.rate_per_s();
  const auto b = SmoothStep<Scalar>::at(transition.progress());
  const Vector delta = Vector(g.position) - rest;
  TrajectoryPoint<Scalar, static_cast<int>(Vector::RowsAtCompileTime)> p;
  p.position = rest + b.value * delta;
  p.velocity = b.value * g.velocity + (b.d1 * sd) * delta;
  p.acceleration =
      b.value * g.acceleration + (Scalar(2) * b.d1 * sd) * g.velocity + (b.d2 * sd * sd) * delta;
  if constexpr (requires { g.jerk; }) {
    p.jerk = b.value * g.jerk + (Scalar(3) * b.d1 * sd) * g.acceleration +
             (Scalar(3) * b.d2 * sd * sd) * g.velocity + (b.d3 * sd * sd * sd) * delta;
  }
  return p;
}

/// The gait blended with the resting posture by a GaitTransition (see the
/// file comment). A PhaseTrajectory when `Gait` is one.
template <typename Scalar, int Dof, typename Gait>
requires PhaseTrajectory<Gait, Scalar, Dof>
class SoftStartTrajectory {
 public:
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Point = TrajectoryPoint<Scalar, Dof>;

  /// `rest_position_rad` and `transition` are read at every call (file
  /// comment). Throws ConfigError for a non-finite resting posture.
  SoftStartTrajectory(const Gait& gait, const Vector& rest_position_rad,
                      const GaitTransition<Scalar>& transition)
      : gait_(gait), rest_(&rest_position_rad), transition_(&transition) {
    for (int i = 0; i < Dof; ++i)
      require_finite(detail::indexed("soft_start.rest_position_rad", i), rest_position_rad[i]);
  }
  /// A temporary would dangle: the posture and the transition must outlive the wrapper.
  SoftStartTrajectory(const Gait&, const Vector&&, const GaitTransition<Scalar>&) = delete;
  SoftStartTrajectory(const Gait&, const Vector&, const GaitTransition<Scalar>&&) = delete;

  Point at_phase(Scalar phase, Scalar speed_factor = Scalar(1)) const noexcept {
    return soft_start_blend(gait_.at_phase(phase, speed_factor), *rest_, *transition_);
  }

  Scalar omega_rad_s() const noexcept { return Scalar(gait_.omega_rad_s()); }
  const Gait& gait() const noexcept { return gait_; }
  const Vector& rest_position_rad() const noexcept { return *rest_; }
  const GaitTransition<Scalar>& transition() const noexcept { return *transition_; }

 private:
  Gait gait_;
  const Vector* rest_;
  const GaitTransition<Scalar>* transition_;
};

}  // namespace rlc
