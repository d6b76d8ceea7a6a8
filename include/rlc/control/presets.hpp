// Named gain presets for the RLC controller.
#pragma once

#include "rlc/control/gains.hpp"

#include <limits>

namespace rlc::presets {

/// Paper Table 2, exactly: Λ = 1, K_p = 10, K_s = 20, N = 20, ψ = 2e-7,
/// h = 1/(1+t)² (InverseSquareSchedule, the controller's default schedule),
/// Θ_j = 5, sgn robust term. The paper has no safeguards: coefficient, L̂ and
/// torque bounds are +inf, guidance 1, L̂(0) = 0. Only the fault limits
/// (|e_f| ≤ 1 rad, dt ≤ 0.1 s) are set; they never act on a sane run.
template <typename Scalar, int Dof = 2>
RlcGains<Scalar, Dof> paper_table2() {
  using G = RlcGains<Scalar, Dof>;
  constexpr Scalar inf = std::numeric_limits<Scalar>::infinity();
  G g;
  g.lambda = G::Vector::Constant(Scalar(1));
  g.kp = G::Vector::Constant(Scalar(10));
  g.ks = G::Vector::Constant(Scalar(20));
  g.basis_size = 20;
  g.theta = Scalar(5);
  g.theta_per_function.clear();
  g.k_max_nm = G::Vector::Constant(inf);
  g.smoothing_per_cycle = Scalar(0);
  g.psi = Scalar(2e-7);
  g.dead_zone_rad_s = Scalar(0);
  g.l_max = G::Vector4::Constant(inf);
  g.l_initial = G::Vector4::Zero();
  g.robust = RobustTerm::kSign;
  g.guidance = Scalar(1);
  g.tau_max_nm = G::Vector::Constant(inf);
  g.max_tracking_error_rad = Scalar(1);
  g.max_dt_s = Scalar(0.1);
  g.freeze_learning_on_saturation = true;
  return g;
}

/// Tuned default for the 2-DOF leg [hip, knee], the preset of the paper
/// reproduction and the patient sweep. Paper feedback gains (so the matched PD
/// baseline is the paper's); a finer basis (N = 100: a node every 30 ms of a
/// 3 s gait, so the stance-step edges are resolved) and faster learning
/// (Θ = 40); coefficient bounds 50 / 30 N·m (above what the heaviest patient
/// of Table 1 needs, below the torque limits 60 / 40 N·m); boundary layer
/// ε = 0.05 rad/s instead of sgn (no chattering into the ropes); a slowly
/// adapting, bounded L̂; tighter fault limits. For long sessions with real
/// sensors: a Q-filter β = 0.05 per cycle on k̂ and a dead zone δ = 0.1 rad/s
/// on ‖e_s‖ in eq. (12), just above what encoder noise alone produces, so
/// neither k̂ nor L̂ integrates noise (soak test, tests/safety). The figures
/// behind these choices: BENCHMARKS.md.
template <typename Scalar>
RlcGains<Scalar, 2> tuned_default() {
  using G = RlcGains<Scalar, 2>;
  G g = paper_table2<Scalar, 2>();
  g.basis_size = 100;
  g.theta = Scalar(40);
  g.k_max_nm << Scalar(50), Scalar(30);
  g.smoothing_per_cycle = Scalar(0.05);
  g.psi = Scalar(1e-3);
  g.dead_zone_rad_s = Scalar(0.1);
  g.l_max << Scalar(2), Scalar(2), Scalar(1), Scalar(0.5);
  g.robust = RobustTerm::kBoundaryLayer;
  g.boundary_layer_rad_s = Scalar(0.05);
  g.tau_max_nm << Scalar(60), Scalar(40);
  g.max_tracking_error_rad = Scalar(0.5);
  // The longest period the default scenario still converges at (ARCHITECTURE.md).
  g.max_dt_s = Scalar(0.01);
  return g;
}

}  // namespace rlc::presets
