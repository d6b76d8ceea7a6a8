// Least-squares fit of an order-H Fourier series to sampled joint angles, as
// the paper fitted its 8th-order gait to motion-capture data. Configuration
// time only: allocates, throws ConfigError when the samples cannot determine
// the 2H+1 coefficients.
#pragma once

#include "rlc/core/validation.hpp"
#include "rlc/trajectory/fourier_series.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>

namespace rlc {

template <typename Scalar, int Order>
struct FourierFit {
  FourierSeries<Scalar, Order> series;
  Scalar rms_residual{0};  ///< root-mean-square of (sample − fit), sample units
};

/// Fits θ(t) ≈ a0 + Σ a_n cos(nωt) + b_n sin(nωt) to the samples (t_s[i],
/// value[i]). Needs at least 2H+1 samples at phases that tell all harmonics
/// apart (e.g. not all at a few phases); otherwise throws, naming the reason.
template <int Order, typename Scalar>
FourierFit<Scalar, Order> fit_fourier_series(const Eigen::Ref<const Eigen::Matrix<Scalar, -1, 1>>& t_s,
                                             const Eigen::Ref<const Eigen::Matrix<Scalar, -1, 1>>& value,
                                             Scalar omega_rad_s) {
  constexpr int kCoefficients = 2 * Order + 1;
  require_positive("fit.omega_rad_s", omega_rad_s);
  if (t_s.size() != value.size())
    detail::throw_config_error("fit.samples", t_s.size(),
                               "time and value counts differ (" + std::to_string(value.size()) +
                                   " values)");
  if (t_s.size() < kCoefficients)
    detail::throw_config_error("fit.samples", t_s.size(),
                               "an order-" + std::to_string(Order) + " fit needs at least " +
                                   std::to_string(kCoefficients) + " samples");
  require_each("fit.t_s", t_s, [](const std::string& f, Scalar x) { require_finite(f, x); });
  require_each("fit.value", value, [](const std::string& f, Scalar x) { require_finite(f, x); });

  Eigen::Matrix<Scalar, -1, -1> design(t_s.size(), kCoefficients);
  for (Eigen::Index i = 0; i < t_s.size(); ++i) {
    const Scalar x = omega_rad_s * t_s[i];
    design(i, 0) = Scalar(1);
    for (int k = 0; k < Order; ++k) {
      design(i, 1 + 2 * k) = std::cos(Scalar(k + 1) * x);
      design(i, 2 + 2 * k) = std::sin(Scalar(k + 1) * x);
    }
  }
  Eigen::ColPivHouseholderQR<Eigen::Matrix<Scalar, -1, -1>> qr(design);
  // Columns have norm ~ sqrt(n); a relative threshold well above rounding.
  qr.setThreshold(Scalar(1e3) * Eigen::NumTraits<Scalar>::epsilon());
  if (qr.rank() < kCoefficients)
    detail::throw_config_error("fit.samples", t_s.size(),
                               "the sample phases determine only " + std::to_string(qr.rank()) +
                                   " of " + std::to_string(kCoefficients) +
                                   " coefficients (too few distinct phases)");
  const Eigen::Matrix<Scalar, kCoefficients, 1> packed = qr.solve(value);
  FourierFit<Scalar, Order> fit;
  fit.series = FourierSeries<Scalar, Order>::from_packed(packed);
  fit.rms_residual = std::sqrt((design * packed - value).squaredNorm() / Scalar(t_s.size()));
  return fit;
}

}  // namespace rlc
