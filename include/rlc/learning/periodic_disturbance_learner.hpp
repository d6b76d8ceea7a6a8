// Periodic-disturbance learner — paper eqs. (13)–(18), indexed by gait phase:
//
//   D̂(φ) = Σ_j k̂_j ξ_j(φ)                        (N·m, one row per joint)
//   dk̂_j/dt = −Θ_j (N/2) e_s ξ_j(φ(t))           eq. (18)
//
// Integration over one control period [t, t + dt] with e_s held (zero-order
// hold, like the torque) is exact: the phase moves Δφ = rate·dt, and
//   ∫ ξ_j dt = (1/rate) ∫ ξ_j dφ  over [φ, φ + Δφ]      (basis.integrate, exact)
// so Δk̂_j = −Θ_j (N/2) e_s ∫ ξ_j dt, touching only the ≤ 3 functions the
// interval meets — O(1) in N. Special cases:
//  - rate = 0 (gait stopped) or Δφ·N ≤ √ε: the midpoint rule ξ_j(φ + Δφ/2)·dt
//    (exact away from nodes; the exact formula would lose precision to
//    cancellation there);
//  - Δφ > 1/N (long step or coarse basis): the step is split into
//    ⌈Δφ·N⌉ equal sub-intervals, each integrated exactly and projected;
//  - Δφ > 1 (more than one gait cycle in a step): refused, kInvalidStep.
//
// Safeguards the paper lacks (docs/design.md §3): box projection |k̂_j^i| ≤ k_max[i]
// after each update (the hats are a partition of unity, so |D̂_i| ≤ k_max[i]
// exactly), freeze/resume, reset, and export/import of k̂ (bit-exact).
//
// Q-filter (smoothing_per_cycle = β ∈ [0, 1], 0 = the paper's law): each time
// the phase passes node j (once per gait cycle), after the learning step,
//   k̂_j ← k̂_j + β ( (k̂_{j−1} + k̂_{j+1})/2 − k̂_j ).
// Why: eq. (18) has no restoring force on the fast node-to-node modes of k̂
// (the leg's inertia filters them out of e_s), so measurement noise — and,
// more slowly, the residual error of a noise-free run — makes them random-walk
// cycle after cycle until the projection stops them, and the tracking error
// creeps up with them (figures: BENCHMARKS.md, "Measured behaviour"; tests/
// learning/test_noise_robustness.cpp). The filter damps the alternating mode by
// about (1 − 2β) per cycle and leaves constant and linear runs of k̂
// unchanged; each new k̂_j is a convex combination of box-projected values, so
// the bound still holds. O(1) per period (the ≤ ⌈Δφ·N⌉ nodes it crosses).
// The price, as for any repetitive-control Q-filter: the paper's Lyapunov
// argument (error → 0) no longer holds exactly; what is learned is the
// disturbance seen through a slight phase-domain smoothing.
#pragma once

#include "rlc/basis/periodic_hat_basis.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/learning/status.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace rlc {

template <typename Scalar, int Dof>
struct DisturbanceLearnerConfig {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  /// Θ, common to every basis function (used when `gain_per_function` is empty).
  Scalar gain{5};
  /// Optional Θ_j per basis function (size N); empty → `gain` for all.
  std::vector<Scalar> gain_per_function{};
  /// Bound on every coefficient of joint i, |k̂_j^i| ≤ k_max_nm[i] (N·m); +inf: none.
  Vector k_max_nm = Vector::Constant(std::numeric_limits<Scalar>::infinity());
  /// Q-filter strength β ∈ [0, 1] per gait cycle (file comment); 0: none (paper).
  Scalar smoothing_per_cycle{0};

  /// Throws ConfigError naming field and value.
  void validate(int basis_size) const {
    require_non_negative("learner.gain", gain);
    if (!gain_per_function.empty() && static_cast<int>(gain_per_function.size()) != basis_size)
      detail::throw_config_error("learner.gain_per_function.size", gain_per_function.size(),
                                 "must be 0 or the basis size " + std::to_string(basis_size));
    for (std::size_t j = 0; j < gain_per_function.size(); ++j)
      require_non_negative(detail::indexed("learner.gain_per_function", j), gain_per_function[j]);
    for (int i = 0; i < Dof; ++i)
      detail::require_bound(detail::indexed("learner.k_max_nm", i), k_max_nm[i]);
    require_in_range("learner.smoothing_per_cycle", smoothing_per_cycle, Scalar(0), Scalar(1));
  }
};

/// A saved patient profile: k̂ in column-major order,
/// coefficients[j·dof + i] = k̂_j^i (N·m). Not real-time (holds a vector).
template <typename Scalar>
struct DisturbanceProfile {
  int dof{0};
  int size{0};  ///< N
  std::vector<Scalar> coefficients{};
};

/// `Basis`: PeriodicHatBasis<Scalar, N or Eigen::Dynamic>. k̂ is fixed-size when
/// N is known at compile time (held inline: keep Dof·N·sizeof(Scalar) under
/// Eigen's 128 kB stack limit, else use Eigen::Dynamic), else allocated once at
/// construction.
template <typename Scalar, int Dof, typename Basis>
class PeriodicDisturbanceLearner {
 public:
  static_assert(Dof >= 1, "PeriodicDisturbanceLearner needs Dof >= 1");
  static constexpr int kSize = Basis::kSize;
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Coefficients = Eigen::Matrix<Scalar, Dof, kSize>;  ///< column j = k̂_j (N·m)
  using GainVector = Eigen::Matrix<Scalar, kSize, 1>;
  using JointMask = std::array<bool, Dof>;
  using Config = DisturbanceLearnerConfig<Scalar, Dof>;

  /// Validates `config` (throws ConfigError); k̂ starts at zero.
  PeriodicDisturbanceLearner(const Basis& basis, const Config& config)
      : basis_(basis),
        k_(Coefficients::Zero(Dof, basis.size())),
        gain_(GainVector::Constant(basis.size(), config.gain)),
        k_max_(config.k_max_nm),
        smoothing_(config.smoothing_per_cycle) {
    config.validate(basis.size());
    for (std::size_t j = 0; j < config.gain_per_function.size(); ++j)
      gain_[static_cast<Eigen::Index>(j)] = config.gain_per_function[j];
    half_n_ = Scalar(basis.size()) / Scalar(2);
    small_span_ = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  }

  int size() const noexcept { return basis_.size(); }
  const Basis& basis() const noexcept { return basis_; }
  const Coefficients& coefficients() const noexcept { return k_; }
  const GainVector& gains() const noexcept { return gain_; }
  const Vector& bound_nm() const noexcept { return k_max_; }
  Scalar smoothing_per_cycle() const noexcept { return smoothing_; }

  /// D̂(φ) = Σ_j k̂_j ξ_j(φ), O(1) (N·m). Zero for a non-finite phase.
  Vector estimate(Scalar phase) const noexcept {
    const auto a = basis_.active(phase);
    return k_.col(a.index[0]) * a.weight[0] + k_.col(a.index[1]) * a.weight[1];
  }

  /// Integrates eq. (18) over one control period of length dt_s starting at
  /// `phase`, with e_s (rad/s) held and the phase advancing at
  /// `phase_rate_hz` = dφ/dt ≥ 0. Joints with mask[i] = false are not updated.
  [[nodiscard]] LearnerStatus update(Scalar phase, Scalar phase_rate_hz, const Vector& e_s,
                                     Scalar dt_s, const JointMask& mask) noexcept {
    if (frozen_) return LearnerStatus::kFrozen;
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return LearnerStatus::kInvalidStep;
    if (!std::isfinite(phase) || !std::isfinite(phase_rate_hz) || phase_rate_hz < Scalar(0) ||
        !e_s.allFinite())
      return LearnerStatus::kInvalidInput;
    const Scalar delta_phase = phase_rate_hz * dt_s;
    if (!(delta_phase <= Scalar(1))) return LearnerStatus::kInvalidStep;
    learn(phase, delta_phase, phase_rate_hz, e_s, dt_s, mask);
    if (smoothing_ > Scalar(0)) smooth_crossed_nodes(phase, delta_phase, mask);
    return LearnerStatus::kOk;
  }

  /// All joints updated.
  [[nodiscard]] LearnerStatus update(Scalar phase, Scalar phase_rate_hz, const Vector& e_s,
                                     Scalar dt_s) noexcept {
    JointMask all;
    all.fill(true);
    return update(phase, phase_rate_hz, e_s, dt_s, all);
  }

  void freeze() noexcept { frozen_ = true; }
  void resume() noexcept { frozen_ = false; }
  bool frozen() const noexcept { return frozen_; }
  /// k̂ = 0 (e.g. between patients). The frozen flag is kept.
  void reset() noexcept { k_.setZero(); }

  /// New bound (configuration time; throws ConfigError). Re-projects k̂.
  void set_bound(const Vector& k_max_nm) {
    for (int i = 0; i < Dof; ++i)
      detail::require_bound(detail::indexed("learner.k_max_nm", i), k_max_nm[i]);
    k_max_ = k_max_nm;
    for (Eigen::Index j = 0; j < k_.cols(); ++j)
      for (int i = 0; i < Dof; ++i) k_(i, j) = detail::clamp(k_(i, j), -k_max_[i], k_max_[i]);
  }

  /// Copies k̂ into `out` (Dof × N). kSizeMismatch (out untouched) otherwise.
  template <typename Derived>
  [[nodiscard]] LearnerStatus export_coefficients(Eigen::DenseBase<Derived>& out) const noexcept {
    if (out.rows() != Dof || out.cols() != k_.cols()) return LearnerStatus::kSizeMismatch;
    out = k_;
    return LearnerStatus::kOk;
  }

  /// Replaces k̂ by `in` (Dof × N), all or nothing: kSizeMismatch for wrong
  /// dimensions, kOutOfBounds if any value is non-finite or exceeds the bound.
  template <typename Derived>
  [[nodiscard]] LearnerStatus import_coefficients(const Eigen::DenseBase<Derived>& in) noexcept {
    if (in.rows() != Dof || in.cols() != k_.cols()) return LearnerStatus::kSizeMismatch;
    for (Eigen::Index j = 0; j < in.cols(); ++j)
      for (int i = 0; i < Dof; ++i)
        if (!within_bound(i, in(i, j))) return LearnerStatus::kOutOfBounds;
    k_ = in;
    return LearnerStatus::kOk;
  }

  /// Saves k̂ as a profile (allocates; not real-time).
  DisturbanceProfile<Scalar> export_profile() const {
    DisturbanceProfile<Scalar> p;
    p.dof = Dof;
    p.size = size();
    p.coefficients.assign(k_.data(), k_.data() + k_.size());
    return p;
  }

  /// Restores a profile, all or nothing (statuses as import_coefficients).
  [[nodiscard]] LearnerStatus import_profile(const DisturbanceProfile<Scalar>& p) noexcept {
    if (p.dof != Dof || p.size != size() ||
        p.coefficients.size() != static_cast<std::size_t>(k_.size()))
      return LearnerStatus::kSizeMismatch;
    return import_coefficients(Eigen::Map<const Eigen::Matrix<Scalar, Dof, Eigen::Dynamic>>(
        p.coefficients.data(), Dof, size()));
  }

 private:
  // Eq. (18) over one period of checked inputs, with e_s held (see update()).
  void learn(Scalar phase, Scalar delta_phase, Scalar phase_rate_hz, const Vector& e_s, Scalar dt_s,
             const JointMask& mask) noexcept {
    const Scalar span = delta_phase * Scalar(basis_.size());  // node spacings covered
    if (span <= small_span_) {
      // Midpoint rule: ∫ξ_j dt ≈ ξ_j(φ + Δφ/2)·dt.
      const auto a = basis_.active(phase + Scalar(0.5) * delta_phase);
      if (a.index[0] == a.index[1]) {  // N = 1
        apply(a.index[0], (a.weight[0] + a.weight[1]) * dt_s, e_s, mask);
      } else {
        apply(a.index[0], a.weight[0] * dt_s, e_s, mask);
        apply(a.index[1], a.weight[1] * dt_s, e_s, mask);
      }
      return;
    }
    const Scalar inv_rate = Scalar(1) / phase_rate_hz;
    if (span <= Scalar(1)) {
      integrate_exact(phase, delta_phase, inv_rate, e_s, mask);
      return;
    }
    // Fallback: ⌈span⌉ ≤ N equal sub-intervals, each ≤ 1/N.
    const int pieces = static_cast<int>(std::ceil(span));
    const Scalar piece = delta_phase / Scalar(pieces);
    for (int p = 0; p < pieces; ++p)
      integrate_exact(phase + Scalar(p) * piece, piece, inv_rate, e_s, mask);
  }

  // The Q-filter step (file comment) at every node j/N in (φ, φ + Δφ].
  void smooth_crossed_nodes(Scalar phase, Scalar delta_phase, const JointMask& mask) noexcept {
    const int n = basis_.size();
    const Scalar start = wrap_phase(phase) * Scalar(n);  // in node spacings, ≥ 0
    const int first = static_cast<int>(start) + 1;
    const int last = static_cast<int>(start + delta_phase * Scalar(n));
    for (int node = first; node <= last; ++node) {
      const int j = node % n;
      const int before = j == 0 ? n - 1 : j - 1;
      const int after = j + 1 == n ? 0 : j + 1;
      for (int i = 0; i < Dof; ++i)
        if (mask[static_cast<std::size_t>(i)])
          k_(i, j) += smoothing_ * (Scalar(0.5) * (k_(i, before) + k_(i, after)) - k_(i, j));
    }
  }

  bool within_bound(int i, Scalar v) const noexcept {
    return std::isfinite(v) && v <= k_max_[i] && v >= -k_max_[i];
  }

  // Exact ∫ over [phase, phase + delta] (0 ≤ delta ≤ 1/N), converted to time.
  void integrate_exact(Scalar phase, Scalar delta, Scalar inv_rate, const Vector& e_s,
                       const JointMask& mask) noexcept {
    const auto in = basis_.integrate(phase, delta);
    for (int k = 0; k < in.count; ++k) apply(in.index[k], in.weight[k] * inv_rate, e_s, mask);
  }

  // k̂_j += −Θ_j (N/2) e_s ∫ξ_j dt, then projection onto the box.
  void apply(int j, Scalar integral_s, const Vector& e_s, const JointMask& mask) noexcept {
    const Scalar c = -gain_[j] * half_n_ * integral_s;
    for (int i = 0; i < Dof; ++i)
      if (mask[static_cast<std::size_t>(i)])
        k_(i, j) = detail::clamp(k_(i, j) + c * e_s[i], -k_max_[i], k_max_[i]);
  }

  Basis basis_;
  Coefficients k_;
  GainVector gain_;
  Vector k_max_;
  Scalar smoothing_{0};
  Scalar half_n_{0};
  Scalar small_span_{0};
  bool frozen_{false};
};

}  // namespace rlc
