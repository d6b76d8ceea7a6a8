// The paper's tension distribution, T = A′⁺τ (eq. 22): minimum-norm, no bounds.
// It can ask a rope to push (T_i < 0) or exceed the drive unit's 400 N; kept as
// the paper's baseline and for comparison with BoundedTensionSolver.
#pragma once

#include "rlc/cable/detail/row_lq.hpp"
#include "rlc/cable/tension_result.hpp"

#include <Eigen/Core>

#include <limits>

namespace rlc {

template <typename Scalar, int Ropes = 6>
class PseudoInverseTensionSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Result = TensionResult<Scalar, Ropes>;

  /// `safe_tension_n`: the tension of every rope on invalid input (a small
  /// preload, the bounded solver's T_min). `rank_tolerance`: σ_min/σ_max of A′
  /// below which it is treated as rank 1 (truncated pseudo-inverse).
  explicit PseudoInverseTensionSolver(Scalar safe_tension_n = Scalar(10),
                                      Scalar rank_tolerance = default_rank_tolerance<Scalar>())
      : safe_tension_n_(safe_tension_n), rank_tolerance_(rank_tolerance) {
    require_non_negative("pseudo_inverse_solver.safe_tension_n", safe_tension_n);
    require_in_range("pseudo_inverse_solver.rank_tolerance", rank_tolerance, Scalar(0), Scalar(1));
  }

  /// T = A′⁺τ (eq. 22). kOk for full rank (residual ≈ 0); kDegenerate when
  /// rank(A′) < 2: the pseudo-inverse of the rank-1 truncation (the
  /// least-squares, minimum-norm T), or T = 0 for A′ = 0. Never NaN.
  [[nodiscard]] Result solve(const Matrix& a, const Vector2& tau_nm) const noexcept {
    Result res;
    if (!a.allFinite() || !tau_nm.allFinite()) {
      res.tensions_n.setConstant(safe_tension_n_);
      res.status = TensionStatus::kInvalidInput;
      res.residual_nm = std::numeric_limits<Scalar>::infinity();
      return res;
    }
    const detail::RowLq<Scalar, Ropes> lq(a, rank_tolerance_);
    if (lq.rank == 2) {
      // A(perm) = L Qᵀ  ⇒  A⁺τ = Q L⁻¹ τ(perm).
      const Vector2 y = lq.whiten(tau_nm[0], tau_nm[1]);
      res.tensions_n = lq.q1 * y[0] + lq.q2 * y[1];
      res.status = TensionStatus::kOk;
    } else if (lq.rank == 1) {
      // Rank-1 truncation w q1ᵀ, w = (l11, l21): pseudo-inverse q1 wᵀ/‖w‖².
      const Scalar t1 = lq.swapped ? tau_nm[1] : tau_nm[0];
      const Scalar t2 = lq.swapped ? tau_nm[0] : tau_nm[1];
      const Scalar w2 = lq.l11 * lq.l11 + lq.l21 * lq.l21;
      res.tensions_n = lq.q1 * ((lq.l11 * t1 + lq.l21 * t2) / w2);
      res.status = TensionStatus::kDegenerate;
    } else {
      res.tensions_n.setZero();
      res.status = TensionStatus::kDegenerate;
    }
    res.achieved_torque_nm = a * res.tensions_n;
    res.residual_nm = (res.achieved_torque_nm - tau_nm).norm();
    // Truthful exactness for the rank-1 case: τ in the range of the truncation.
    const Scalar scale =
        a.cwiseAbs().sum() * res.tensions_n.cwiseAbs().maxCoeff() + tau_nm.cwiseAbs().sum();
    res.torque_exact =
        res.status == TensionStatus::kOk ||
        res.residual_nm <= Scalar(8 * Ropes) * Eigen::NumTraits<Scalar>::epsilon() * scale;
    return res;
  }

 private:
  Scalar safe_tension_n_;
  Scalar rank_tolerance_;
};

static_assert(TensionSolver<PseudoInverseTensionSolver<double>, double, 6>);
static_assert(TensionSolver<PseudoInverseTensionSolver<float>, float, 6>);

}  // namespace rlc
