// Decay schedules h(t) for the impedance-bound law (eq. 12): h > 0, h → 0,
// ∫h < ∞. A schedule is any copyable type with `Scalar operator()(Scalar t_s)
// const noexcept` (t_s: time since start, s; h in 1/s).
#pragma once

#include <concepts>

namespace rlc {

template <typename F, typename Scalar>
concept DecaySchedule = std::copy_constructible<F> && requires(const F& f, Scalar t) {
  { f(t) }
  noexcept->std::convertible_to<Scalar>;
};

/// h(t) = 1/(1+t)² — the paper's choice (Table 2). ∫₀ᵗ h = t/(1+t).
template <typename Scalar>
struct InverseSquareSchedule {
  Scalar operator()(Scalar t_s) const noexcept {
    const Scalar u = Scalar(1) + t_s;
    return Scalar(1) / (u * u);
  }
};

/// h(t) = value (constant leakage; value = 0 gives the pure integrator).
template <typename Scalar>
struct ConstantSchedule {
  Scalar value{0};
  Scalar operator()(Scalar) const noexcept { return value; }
};

}  // namespace rlc
