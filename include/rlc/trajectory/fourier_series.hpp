// A truncated Fourier series of compile-time order H — paper eqs. (1)–(2):
//
//   θ(x) = a0 + Σ_{n=1..H} [ a_n cos(n x) + b_n sin(n x) ],   x = ω t  (rad)
//
// All harmonics come from one sin/cos pair through the angle-addition
// recurrence; derivatives are analytic. No allocation, noexcept.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace rlc {

/// Value and the first three derivatives of a series with respect to its
/// angle argument x (units of the coefficients, per rad^k).
template <typename Scalar>
struct SeriesSample {
  Scalar value{0};
  Scalar d1{0};  ///< dθ/dx
  Scalar d2{0};  ///< d²θ/dx²
  Scalar d3{0};  ///< d³θ/dx³
};

template <typename Scalar, int Order>
struct FourierSeries {
  static_assert(Order >= 1, "FourierSeries needs order H >= 1");
  static constexpr int kOrder = Order;

  Scalar a0{0};                   ///< constant term
  std::array<Scalar, Order> a{};  ///< a[n-1] multiplies cos(n x)
  std::array<Scalar, Order> b{};  ///< b[n-1] multiplies sin(n x)

  /// Value and derivatives with respect to x at angle x (rad).
  SeriesSample<Scalar> sample(Scalar x) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar c1 = cos(x);
    const Scalar s1 = sin(x);
    Scalar cn = c1;
    Scalar sn = s1;
    SeriesSample<Scalar> out;
    out.value = a0;
    for (int k = 0; k < Order; ++k) {
      const Scalar n = Scalar(k + 1);
      const Scalar even = a[k] * cn + b[k] * sn;  // a cos + b sin
      const Scalar odd = b[k] * cn - a[k] * sn;   // -a sin + b cos
      out.value += even;
      out.d1 += n * odd;
      out.d2 -= n * n * even;
      out.d3 -= n * n * n * odd;
      // cos((n+1)x), sin((n+1)x) by angle addition.
      const Scalar c_next = cn * c1 - sn * s1;
      sn = sn * c1 + cn * s1;
      cn = c_next;
    }
    return out;
  }

  /// Value only, at angle x (rad).
  Scalar value(Scalar x) const noexcept { return sample(x).value; }

  /// Coefficients in the order [a0, a1, b1, a2, b2, …] (2H+1 values).
  Eigen::Matrix<Scalar, 2 * Order + 1, 1> packed() const noexcept {
    Eigen::Matrix<Scalar, 2 * Order + 1, 1> v;
    v[0] = a0;
    for (int k = 0; k < Order; ++k) {
      v[1 + 2 * k] = a[k];
      v[2 + 2 * k] = b[k];
    }
    return v;
  }

  /// Inverse of packed().
  static FourierSeries from_packed(const Eigen::Matrix<Scalar, 2 * Order + 1, 1>& v) noexcept {
    FourierSeries s;
    s.a0 = v[0];
    for (int k = 0; k < Order; ++k) {
      s.a[k] = v[1 + 2 * k];
      s.b[k] = v[2 + 2 * k];
    }
    return s;
  }

  /// Every coefficient multiplied by `factor` (e.g. a degree → radian conversion).
  FourierSeries scaled(Scalar factor) const noexcept {
    FourierSeries s = *this;
    s.a0 *= factor;
    for (int k = 0; k < Order; ++k) {
      s.a[k] *= factor;
      s.b[k] *= factor;
    }
    return s;
  }

  template <typename Other>
  FourierSeries<Other, Order> cast() const noexcept {
    FourierSeries<Other, Order> s;
    s.a0 = Other(a0);
    for (int k = 0; k < Order; ++k) {
      s.a[k] = Other(a[k]);
      s.b[k] = Other(b[k]);
    }
    return s;
  }
};

}  // namespace rlc
