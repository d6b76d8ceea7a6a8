// Feasibility of bounded tensions along a trajectory: for the joint torques a
// controller needs over (e.g.) one gait cycle, do tensions in [T_min, T_max]
// exist at every sample, and with what margin?
#pragma once

#include "rlc/cable/bounded_tension_solver.hpp"
#include "rlc/cable/pseudo_inverse_solver.hpp"
#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/torque_polygon.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>

namespace rlc {

/// One sample: posture q = [hip, knee] (rad) and the joint torque needed there (N·m).
template <typename Scalar>
struct FeasibilitySample {
  Eigen::Matrix<Scalar, 2, 1> q_rad{Eigen::Matrix<Scalar, 2, 1>::Zero()};
  Eigen::Matrix<Scalar, 2, 1> tau_nm{Eigen::Matrix<Scalar, 2, 1>::Zero()};
};

template <typename Scalar>
struct FeasibilityReport {
  bool feasible{true};  ///< bounded tensions give τ exactly at every sample
  std::size_t samples{0};
  std::size_t infeasible_samples{0};  ///< samples with a status other than kOk/kAtBound
  /// Smallest distance of any tension from its bounds, min_i min(T_i − T_min,i,
  /// T_max,i − T_i) (N), over the exact samples; 0 when a rope sits at a bound.
  Scalar min_tension_margin_n{std::numeric_limits<Scalar>::infinity()};
  std::size_t worst_sample{0};  ///< index of the smallest tension margin (or, if
                                ///< infeasible, of the largest residual)
  Scalar worst_residual_nm{0};  ///< max ‖A′T − τ‖ over all samples
  std::size_t worst_residual_sample{0};
  /// Smallest signed distance of τ to the boundary of the achievable torque
  /// polygon (torque_margin_nm), N·m; negative where infeasible.
  Scalar min_torque_margin_nm{std::numeric_limits<Scalar>::infinity()};
  std::size_t min_torque_margin_sample{0};
  Scalar min_tension_n{std::numeric_limits<Scalar>::infinity()};   ///< over all samples
  Scalar max_tension_n{-std::numeric_limits<Scalar>::infinity()};  ///< over all samples
  /// What the paper's T = A′⁺τ (eq. 22) would have asked for at the same
  /// samples (finite samples only): can be negative or above T_max.
  Scalar pinv_min_tension_n{std::numeric_limits<Scalar>::infinity()};
  Scalar pinv_max_tension_n{-std::numeric_limits<Scalar>::infinity()};
};

namespace detail {

template <typename Scalar, int Ropes, typename Get>
FeasibilityReport<Scalar> check_feasibility_impl(const RopeGeometry<Scalar, Ropes>& geometry,
                                                 const BoundedTensionSolver<Scalar, Ropes>& solver,
                                                 std::size_t n, Get get) noexcept {
  FeasibilityReport<Scalar> rep;
  const auto& lim = solver.limits();
  const PseudoInverseTensionSolver<Scalar, Ropes> pinv(lim.min_n.minCoeff());
  Scalar worst_infeasible_residual = -1;
  for (std::size_t k = 0; k < n; ++k) {
    const FeasibilitySample<Scalar> s = get(k);
    ++rep.samples;
    const bool finite_q = s.q_rad.allFinite();
    Eigen::Matrix<Scalar, 2, Ropes> a = structure_matrix(geometry, s.q_rad);
    if (!finite_q) a.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
    const TensionResult<Scalar, Ropes> res = solver.solve(a, s.tau_nm);
    const Scalar tm = torque_margin_nm(a, lim, s.tau_nm);
    if (k == 0 || tm < rep.min_torque_margin_nm) {
      rep.min_torque_margin_nm = tm;
      rep.min_torque_margin_sample = k;
    }
    if (k == 0 || res.residual_nm > rep.worst_residual_nm) {
      rep.worst_residual_nm = res.residual_nm;
      rep.worst_residual_sample = k;
    }
    const TensionResult<Scalar, Ropes> paper = pinv.solve(a, s.tau_nm);
    if (paper.status != TensionStatus::kInvalidInput) {
      rep.pinv_min_tension_n = std::min(rep.pinv_min_tension_n, paper.tensions_n.minCoeff());
      rep.pinv_max_tension_n = std::max(rep.pinv_max_tension_n, paper.tensions_n.maxCoeff());
    }
    rep.min_tension_n = std::min(rep.min_tension_n, res.tensions_n.minCoeff());
    rep.max_tension_n = std::max(rep.max_tension_n, res.tensions_n.maxCoeff());
    if (res.exact()) {
      const Scalar margin = std::min((res.tensions_n - lim.min_n).minCoeff(),
                                     (lim.max_n - res.tensions_n).minCoeff());
      if (margin < rep.min_tension_margin_n) {
        rep.min_tension_margin_n = margin;
        if (rep.feasible) rep.worst_sample = k;
      }
    } else {
      if (rep.feasible || res.residual_nm > worst_infeasible_residual) rep.worst_sample = k;
      worst_infeasible_residual = std::max(worst_infeasible_residual, res.residual_nm);
      rep.feasible = false;
      ++rep.infeasible_samples;
    }
  }
  return rep;
}

}  // namespace detail

/// Solves the bounded tensions at every sample and reports feasibility and
/// margins. noexcept and allocation-free; an empty span gives feasible = true
/// with samples = 0. Non-finite samples count as infeasible.
template <typename Scalar, int Ropes>
FeasibilityReport<Scalar> check_feasibility(
    const RopeGeometry<Scalar, Ropes>& geometry, const BoundedTensionSolver<Scalar, Ropes>& solver,
    std::span<const FeasibilitySample<Scalar>> samples) noexcept {
  return detail::check_feasibility_impl(geometry, solver, samples.size(),
                                        [&](std::size_t k) { return samples[k]; });
}

/// Same, with postures and torques in two parallel spans (the shorter length counts).
template <typename Scalar, int Ropes>
FeasibilityReport<Scalar> check_feasibility(
    const RopeGeometry<Scalar, Ropes>& geometry, const BoundedTensionSolver<Scalar, Ropes>& solver,
    std::span<const Eigen::Matrix<Scalar, 2, 1>> q_rad,
    std::span<const Eigen::Matrix<Scalar, 2, 1>> tau_nm) noexcept {
  return detail::check_feasibility_impl(geometry, solver, std::min(q_rad.size(), tau_nm.size()),
                                        [&](std::size_t k) {
                                          return FeasibilitySample<Scalar>{q_rad[k], tau_nm[k]};
                                        });
}

}  // namespace rlc
