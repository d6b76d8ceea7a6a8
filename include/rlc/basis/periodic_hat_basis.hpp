// N periodic piecewise-linear "hat" shape functions on the gait-phase circle —
// paper eqs. (15)–(17), with time replaced by phase φ ∈ [0, 1):
//
//   ξ_j(φ) = max(0, 1 − N·d(φ, j/N)),  d = distance on the circle of length 1.
//
// Node j sits at φ = j/N, each support is 2/N wide and ξ_0 wraps across φ = 0.
// They sum to one (partition of unity) and at most two are non-zero at any
// phase, so evaluation is O(1) in N.
//
// Small N: N = 1 gives the single function ξ_0 ≡ 1 (a learner then learns a
// constant). N = 2 gives two hats whose supports both cover the whole circle,
// ξ_0(φ) = 1 − 2 d(φ, 0) and ξ_1 = 1 − ξ_0. Both follow from the formula above.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <cmath>

namespace rlc {

/// The (at most two) non-zero basis functions at one phase: ξ_index[k] =
/// weight[k]. For N = 1 both entries name index 0 and their weights add up.
template <typename Scalar>
struct HatActive {
  int index[2]{0, 0};
  Scalar weight[2]{0, 0};
};

/// ∫ ξ_j dφ over a phase interval: at most three functions are touched by an
/// interval no longer than one node spacing. Indices are distinct.
template <typename Scalar>
struct HatIntegral {
  int count{0};
  int index[3]{0, 0, 0};
  Scalar weight[3]{0, 0, 0};  ///< ∫ξ_index[k] dφ over the interval (phase units)
  bool ok{false};             ///< false: bad interval (non-finite, < 0 or > 1/N)
};

/// `Size`: N at compile time, or Eigen::Dynamic to fix it at construction.
template <typename Scalar, int Size = Eigen::Dynamic>
class PeriodicHatBasis {
 public:
  static constexpr int kSize = Size;
  using DenseVector = Eigen::Matrix<Scalar, Size, 1>;

  /// Compile-time N.
  PeriodicHatBasis() requires(Size != Eigen::Dynamic) : size_(Size) {
    static_assert(Size == Eigen::Dynamic || Size >= 1, "PeriodicHatBasis needs N >= 1");
  }

  /// Run-time N (must equal Size when Size is fixed). Throws ConfigError for N < 1.
  explicit PeriodicHatBasis(int size) : size_(size) {
    if (size < 1) detail::throw_config_error("basis.size", size, "must be >= 1");
    if (Size != Eigen::Dynamic && size != Size)
      detail::throw_config_error("basis.size", size, "differs from the compile-time size");
  }

  int size() const noexcept { return size_; }
  /// Width of one support, 2/N, in phase units.
  Scalar support_width() const noexcept { return Scalar(2) / Scalar(size_); }

  /// The non-zero functions at phase φ (wrapped onto [0,1)), O(1).
  /// A non-finite phase gives two zero weights.
  HatActive<Scalar> active(Scalar phase) const noexcept {
    HatActive<Scalar> out;
    if (!std::isfinite(phase)) return out;
    int cell;
    Scalar u;
    locate(wrap_phase(phase), cell, u);
    out.index[0] = cell;
    out.index[1] = next(cell);
    out.weight[0] = Scalar(1) - u;
    out.weight[1] = u;
    return out;
  }

  /// ∫ ξ_j dφ over [φ_start, φ_start + Δφ], exact, O(1). Needs 0 ≤ Δφ ≤ 1/N.
  HatIntegral<Scalar> integrate(Scalar phase_start, Scalar delta_phase) const noexcept {
    HatIntegral<Scalar> out;
    const Scalar span = delta_phase * Scalar(size_);  // in node spacings
    if (!std::isfinite(phase_start) || !std::isfinite(span) || span < Scalar(0) ||
        span > Scalar(1))
      return out;
    int cell;
    Scalar u0;
    locate(wrap_phase(phase_start), cell, u0);
    const Scalar h = Scalar(1) / Scalar(size_);
    const Scalar u1 = u0 + span;
    if (u1 <= Scalar(1)) {
      add_cell(out, cell, u0, u1, h);
    } else {  // crosses node cell+1
      add_cell(out, cell, u0, Scalar(1), h);
      add_cell(out, next(cell), Scalar(0), u1 - Scalar(1), h);
    }
    out.ok = true;
    return out;
  }

  /// ξ_j(φ) for one j, O(1).
  Scalar value(int j, Scalar phase) const noexcept {
    const auto a = active(phase);
    Scalar v(0);
    for (int k = 0; k < 2; ++k)
      if (a.index[k] == j) v += a.weight[k];
    return v;
  }

  /// All N values at φ, for tests and plots (O(N)). Writes into `out` (size N).
  template <typename Derived>
  void dense(Scalar phase, Eigen::MatrixBase<Derived>& out) const noexcept {
    out.setZero();
    const auto a = active(phase);
    out[a.index[0]] += a.weight[0];
    out[a.index[1]] += a.weight[1];
  }

  /// All N values at φ (allocates when N is dynamic).
  DenseVector dense(Scalar phase) const {
    DenseVector v(size_);
    dense(phase, v);
    return v;
  }

 private:
  int next(int cell) const noexcept { return cell + 1 < size_ ? cell + 1 : 0; }

  // Phase φ ∈ [0,1) → cell j = ⌊φN⌋ ∈ [0, N) and offset u = φN − j ∈ [0, 1].
  void locate(Scalar phase, int& cell, Scalar& u) const noexcept {
    const Scalar x = phase * Scalar(size_);
    cell = static_cast<int>(x);  // phase ≥ 0 so truncation is floor
    if (cell >= size_) cell = size_ - 1;  // φN may round up to N
    u = x - Scalar(cell);
    if (u > Scalar(1)) u = Scalar(1);
  }

  // On cell j, ξ_j = 1 − u and ξ_{j+1} = u, with dφ = h du.
  void add_cell(HatIntegral<Scalar>& out, int cell, Scalar ua, Scalar ub, Scalar h) const noexcept {
    const Scalar rising = Scalar(0.5) * (ub * ub - ua * ua) * h;  // ∫ u dφ
    const Scalar falling = (ub - ua) * h - rising;                  // ∫ (1 − u) dφ
    accumulate(out, cell, falling);
    accumulate(out, next(cell), rising);
  }

  static void accumulate(HatIntegral<Scalar>& out, int index, Scalar w) noexcept {
    for (int k = 0; k < out.count; ++k)
      if (out.index[k] == index) {
        out.weight[k] += w;
        return;
      }
    out.index[out.count] = index;
    out.weight[out.count] = w;
    ++out.count;
  }

  int size_;
};

}  // namespace rlc
