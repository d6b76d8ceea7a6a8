// Gains of the RLC (eq. 19) and PD controllers, validated at construction.
#pragma once

#include "rlc/core/validation.hpp"
#include "rlc/learning/impedance_bound_law.hpp"
#include "rlc/learning/periodic_disturbance_learner.hpp"
#include "rlc/learning/status.hpp"

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace rlc {

/// Robust term r(e_s) of eq. (19): the paper's element-wise sgn, or the
/// boundary layer sat(e_s/ε) that removes chattering.
enum class RobustTerm { kSign, kBoundaryLayer };

namespace detail {
template <typename Scalar, int Dof, typename Check>
void require_each_joint(const std::string& field, const Eigen::Matrix<Scalar, Dof, 1>& v,
                        Check check) {
  for (int i = 0; i < Dof; ++i) check(detail::indexed(field, i), v[i]);
}
}  // namespace detail

/// Gains of RepetitiveLearningController. Member defaults are the paper's
/// Table 2 with every safeguard off (bounds +inf) except the fault limits.
template <typename Scalar, int Dof>
struct RlcGains {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Vector4 = Eigen::Matrix<Scalar, 4, 1>;
  static constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();

  Vector lambda = Vector::Constant(Scalar(1));  ///< Λ diagonal (1/s), > 0
  Vector kp = Vector::Constant(Scalar(10));     ///< K_p diagonal (N·m/rad), ≥ 0
  Vector ks = Vector::Constant(Scalar(20));     ///< K_s diagonal (N·m·s/rad), > 0
  int basis_size{20};                           ///< N ≥ 1 (= Basis::kSize when fixed)
  Scalar theta{5};                              ///< Θ_j, common (eq. 18), ≥ 0
  std::vector<Scalar> theta_per_function{};     ///< optional Θ_j per function (size N)
  Vector k_max_nm = Vector::Constant(kInf);     ///< |k̂_j^i| ≤ k_max[i] (N·m), > 0
  Scalar smoothing_per_cycle{0};                ///< Q-filter β ∈ [0, 1] on k̂ (0: paper)
  Scalar psi{Scalar(2e-7)};                     ///< ψ of eq. (12), ≥ 0
  Vector4 l_max = Vector4::Constant(kInf);      ///< L̂ ≤ L̄ per component, ≥ 0
  Vector4 l_initial = Vector4::Zero();          ///< L̂(0), in [0, L̄]
  Scalar dead_zone_rad_s{0};                    ///< δ on ‖e_s‖ in eq. (12), ≥ 0 (0: paper)
  RobustTerm robust{RobustTerm::kSign};
  Scalar boundary_layer_rad_s{Scalar(0.05)};   ///< ε (rad/s), > 0 with kBoundaryLayer
  Scalar guidance{1};                          ///< g ∈ [0,1] on D̂ and the robust term
  Vector tau_max_nm = Vector::Constant(kInf);  ///< |τ_i| ≤ τ_max[i] (N·m), > 0
  Scalar max_tracking_error_rad{1};            ///< |e_f,i| above this is a fault, > 0
  Scalar max_dt_s{Scalar(0.1)};                ///< longest accepted control period, > 0
  bool freeze_learning_on_saturation{true};    ///< anti-windup
  /// D̂ is read this far ahead of the period's time (s, ≥ 0; 0: the paper):
  /// the loop's delay from a sample to the torque acting, so that k̂_j is the
  /// torque that acts at φ_j and learning on a delayed loop stays in phase.
  Scalar learning_lead_s{0};

  /// Throws ConfigError naming the field and its value.
  void validate() const {
    using detail::require_each_joint;
    require_each_joint("rlc.lambda", lambda,
                       [](const std::string& f, Scalar x) { require_positive(f, x); });
    require_each_joint("rlc.kp", kp,
                       [](const std::string& f, Scalar x) { require_non_negative(f, x); });
    require_each_joint("rlc.ks", ks,
                       [](const std::string& f, Scalar x) { require_positive(f, x); });
    if (basis_size < 1) detail::throw_config_error("rlc.basis_size", basis_size, "must be >= 1");
    require_non_negative("rlc.theta", theta);
    if (!theta_per_function.empty() && static_cast<int>(theta_per_function.size()) != basis_size)
      detail::throw_config_error("rlc.theta_per_function.size", theta_per_function.size(),
                                 "must be 0 or basis_size = " + std::to_string(basis_size));
    for (std::size_t j = 0; j < theta_per_function.size(); ++j)
      require_non_negative(detail::indexed("rlc.theta_per_function", j), theta_per_function[j]);
    require_each_joint("rlc.k_max_nm", k_max_nm,
                       [](const std::string& f, Scalar x) { detail::require_bound(f, x); });
    require_in_range("rlc.smoothing_per_cycle", smoothing_per_cycle, Scalar(0), Scalar(1));
    require_non_negative("rlc.psi", psi);
    require_non_negative("rlc.dead_zone_rad_s", dead_zone_rad_s);
    for (int k = 0; k < 4; ++k) {
      const std::string idx = detail::indexed("", k);
      detail::require_non_negative_bound("rlc.l_max" + idx, l_max[k]);
      require_non_negative("rlc.l_initial" + idx, l_initial[k]);
      if (l_initial[k] > l_max[k])
        detail::throw_config_error("rlc.l_initial" + idx, l_initial[k], "must not exceed l_max");
    }
    if (robust == RobustTerm::kBoundaryLayer)
      require_positive("rlc.boundary_layer_rad_s", boundary_layer_rad_s);
    require_in_range("rlc.guidance", guidance, Scalar(0), Scalar(1));
    require_each_joint("rlc.tau_max_nm", tau_max_nm,
                       [](const std::string& f, Scalar x) { detail::require_bound(f, x); });
    detail::require_bound("rlc.max_tracking_error_rad", max_tracking_error_rad);
    require_positive("rlc.max_dt_s", max_dt_s);
    require_in_range("rlc.learning_lead_s", learning_lead_s, Scalar(0), Scalar(1));
  }

  DisturbanceLearnerConfig<Scalar, Dof> learner_config() const {
    DisturbanceLearnerConfig<Scalar, Dof> c;
    c.gain = theta;
    c.gain_per_function = theta_per_function;
    c.k_max_nm = k_max_nm;
    c.smoothing_per_cycle = smoothing_per_cycle;
    return c;
  }

  ImpedanceBoundConfig<Scalar> impedance_config() const {
    ImpedanceBoundConfig<Scalar> c;
    c.psi = psi;
    c.l_max = l_max;
    c.l_initial = l_initial;
    c.dead_zone_rad_s = dead_zone_rad_s;
    return c;
  }
};

/// Gains of PdController, τ = −K_p e_f − K_d ė_f.
template <typename Scalar, int Dof>
struct PdGains {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  static constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();

  Vector kp = Vector::Constant(Scalar(30));    ///< N·m/rad, ≥ 0
  Vector kd = Vector::Constant(Scalar(20));    ///< N·m·s/rad, ≥ 0
  Vector tau_max_nm = Vector::Constant(kInf);  ///< > 0
  Scalar max_tracking_error_rad{1};            ///< > 0
  Scalar max_dt_s{Scalar(0.1)};                ///< > 0

  void validate() const {
    using detail::require_each_joint;
    require_each_joint("pd.kp", kp,
                       [](const std::string& f, Scalar x) { require_non_negative(f, x); });
    require_each_joint("pd.kd", kd,
                       [](const std::string& f, Scalar x) { require_non_negative(f, x); });
    require_each_joint("pd.tau_max_nm", tau_max_nm,
                       [](const std::string& f, Scalar x) { detail::require_bound(f, x); });
    detail::require_bound("pd.max_tracking_error_rad", max_tracking_error_rad);
    require_positive("pd.max_dt_s", max_dt_s);
  }
};

/// The fair PD baseline for an RLC: RLC's linear feedback is
///   −K_p e_f − K_s e_s = −(K_p + K_s Λ) e_f − K_s ė_f,
/// so PD with K_p' = K_p + K_s Λ and K_d = K_s applies exactly the same
/// feedback (same stiffness, damping, bandwidth, saturation and fault limits)
/// and the comparison isolates what learning adds, g(D̂ − r(e_s) L̂ᵀΦ).
/// Paper Table 2 gives K_p' = 30 N·m/rad, K_d = 20 N·m·s/rad.
template <typename Scalar, int Dof>
PdGains<Scalar, Dof> pd_gains_matching(const RlcGains<Scalar, Dof>& rlc) {
  PdGains<Scalar, Dof> pd;
  pd.kp = rlc.kp + rlc.ks.cwiseProduct(rlc.lambda);
  pd.kd = rlc.ks;
  pd.tau_max_nm = rlc.tau_max_nm;
  pd.max_tracking_error_rad = rlc.max_tracking_error_rad;
  pd.max_dt_s = rlc.max_dt_s;
  return pd;
}

}  // namespace rlc
