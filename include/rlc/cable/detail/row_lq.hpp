// Row-pivoted Gram–Schmidt (LQ) of the 2×R structure matrix A′ (m), optionally
// restricted to a subset of its columns: the one implementation behind every
// tension solver (normalised form RowLq, square-root-free form SqrtFreeLq).
#pragma once

#include <Eigen/Core>

#include <utility>

namespace rlc::detail {

/// The two rows of A′ (m) as column vectors r1, r2, with the columns not
/// `selected` set to zero (selected = nullptr: every column), the row of the
/// larger squared norm first (ties: row 0 stays first). s1, s2: ‖r1‖², ‖r2‖²
/// (m²). Returns whether the rows were exchanged (the permutation P).
template <typename Scalar, int Ropes>
bool pivoted_rows(const Eigen::Matrix<Scalar, 2, Ropes>& a, const bool* selected,
                  Eigen::Matrix<Scalar, Ropes, 1>& r1, Eigen::Matrix<Scalar, Ropes, 1>& r2,
                  Scalar& s1, Scalar& s2) noexcept {
  if (selected) {
    for (int i = 0; i < Ropes; ++i) {
      r1[i] = selected[i] ? a(0, i) : Scalar(0);
      r2[i] = selected[i] ? a(1, i) : Scalar(0);
    }
  } else {
    r1 = a.row(0).transpose();
    r2 = a.row(1).transpose();
  }
  s1 = r1.squaredNorm();
  s2 = r2.squaredNorm();
  if (!(s2 > s1)) return false;
  r1.swap(r2);
  std::swap(s1, s2);
  return true;
}

/// How much of the factor RowLq computes.
enum class LqRows {
  kFirst,  ///< l11, q1 and l21 = q1ᵀr2 only (no re-orthogonalisation, l22 = 0, q2 = 0)
  kBoth,   ///< the full factor
};

/// LQ factor of A′_F (the selected columns of A′, the others zeroed):
/// P·A′_F = L·Qᵀ, L = [l11 0; l21 l22] lower triangular (m), Q = [q1 q2]
/// (R×2, orthonormal columns, dimensionless). rank: 0 when A′_F = 0, 1 when
/// l22 ≤ rank_tolerance·l11 (≈ σ_min/σ_max; then q2 = 0), else 2. q2 is
/// re-orthogonalised once against q1 ("twice is enough"): accurate to
/// eps·cond(A′_F), never through the normal equations.
template <typename Scalar, int Ropes>
struct RowLq {
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector = Eigen::Matrix<Scalar, Ropes, 1>;

  int rank{0};
  bool swapped{false};  ///< P exchanges the rows (row 1 of A′_F has the larger norm)
  Scalar l11{0}, l21{0}, l22{0};
  Vector q1{Vector::Zero()}, q2{Vector::Zero()};

  RowLq() = default;
  /// Every column of A′.
  RowLq(const Matrix& a, Scalar rank_tolerance) noexcept : RowLq(a, nullptr, rank_tolerance) {}
  /// The columns i with selected[i] (nullptr: all). rank_tolerance is unused for LqRows::kFirst.
  RowLq(const Matrix& a, const bool* selected, Scalar rank_tolerance,
        LqRows rows = LqRows::kBoth) noexcept {
    Vector r1, r2;
    Scalar s1, s2;
    swapped = pivoted_rows(a, selected, r1, r2, s1, s2);
    l11 = r1.norm();
    if (!(l11 > Scalar(0))) return;  // A′_F = 0
    q1 = r1 / l11;
    l21 = q1.dot(r2);
    rank = 1;
    if (rows == LqRows::kFirst) return;
    Vector v = r2 - l21 * q1;
    const Scalar again = q1.dot(v);  // re-orthogonalise once (twice is enough)
    v -= again * q1;
    l21 += again;
    l22 = v.norm();
    if (!(l22 > rank_tolerance * l11)) return;
    rank = 2;
    q2 = v / l22;
  }

  bool full_rank() const noexcept { return rank == 2; }

  /// Row i of Q (= L⁻¹P a_i for a selected column a_i, orthonormal to round-off).
  Eigen::Matrix<Scalar, 2, 1> q_row(int i) const noexcept { return {q1[i], q2[i]}; }

  /// L⁻¹P·(v0, v1) (full rank only): a torque (N·m) gives a force (N).
  Eigen::Matrix<Scalar, 2, 1> whiten(Scalar v0, Scalar v1) const noexcept {
    const Scalar a = swapped ? v1 : v0, b = swapped ? v0 : v1;
    const Scalar w1 = a / l11;
    return {w1, (b - l21 * w1) / l22};
  }
};

/// RowLq without its square roots, for the bounded solver's steps: the same
/// pivoting and Gram–Schmidt, unnormalised: P·A′_F = [1 0; μ 1]·[u1ᵀ; u2ᵀ]
/// with u1 ⟂ u2 (m), n_k = ‖u_k‖² (m²), d_k = 1/n_k. In RowLq's terms
/// n1 = l11², n2 = l22², μ = l21/l11 and q_k = u_k/√n_k, so
/// whiten(v) = D^{-1/2}·lower(v) and q_row(i) = D^{-1/2}·row(i) (D = diag(n1, n2)):
/// every product of two of them is one with D⁻¹ in between, no square root.
/// full_rank: n2 > rank_tolerance²·n1 (RowLq's rank == 2); d2 = 0 otherwise.
template <typename Scalar, int Ropes>
struct SqrtFreeLq {
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector = Eigen::Matrix<Scalar, Ropes, 1>;

  bool swapped{false};
  bool full_rank{false};
  Scalar mu{0}, n1{0}, n2{0}, d1{0}, d2{0};
  Vector u1, u2;

  SqrtFreeLq(const Matrix& a, const bool* selected, Scalar rank_tolerance) noexcept {
    Scalar s1, s2;
    swapped = pivoted_rows(a, selected, u1, u2, s1, s2);
    n1 = s1;
    if (!(n1 > Scalar(0))) return;
    d1 = Scalar(1) / n1;
    mu = u1.dot(u2) * d1;
    u2 -= mu * u1;
    const Scalar again = u1.dot(u2) * d1;  // re-orthogonalise once (twice is enough)
    u2 -= again * u1;
    mu += again;
    n2 = u2.squaredNorm();
    full_rank = n2 > rank_tolerance * rank_tolerance * n1;  // l22 > rank_tolerance·l11
    if (full_rank) d2 = Scalar(1) / n2;
  }

  /// [1 0; −μ 1]·P·(v0, v1).
  Eigen::Matrix<Scalar, 2, 1> lower(Scalar v0, Scalar v1) const noexcept {
    const Scalar a = swapped ? v1 : v0, b = swapped ? v0 : v1;
    return {a, b - mu * a};
  }
  /// D⁻¹·z.
  Eigen::Matrix<Scalar, 2, 1> weigh(const Eigen::Matrix<Scalar, 2, 1>& z) const noexcept {
    return {z[0] * d1, z[1] * d2};
  }
  Eigen::Matrix<Scalar, 2, 1> row(int i) const noexcept { return {u1[i], u2[i]}; }
};

}  // namespace rlc::detail
