// Additive Gaussian measurement noise on θ (rad) and θ̇ (rad/s), for the
// simulated sensor. Seeded std::mt19937_64; the normal deviates come from a
// Box–Muller transform written here (not std::normal_distribution, whose
// output differs between standard libraries), so a seed gives the same noise
// sequence on every platform. apply() is noexcept and allocation-free.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace rlc {

template <typename Scalar>
class MeasurementNoise {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;

  struct Parameters {
    Vector2 position_sigma_rad = Vector2::Zero();    ///< σ per joint [hip, knee]
    Vector2 velocity_sigma_rad_s = Vector2::Zero();  ///< σ per joint
    std::uint64_t seed = 42;
  };

  MeasurementNoise() : MeasurementNoise(Parameters{}) {}

  /// Throws ConfigError for negative or non-finite σ.
  explicit MeasurementNoise(const Parameters& p) : p_(p), rng_(p.seed) {
    const auto nonneg = [](const std::string& f, Scalar v) { require_non_negative(f, v); };
    require_each("measurement_noise.position_sigma_rad", p.position_sigma_rad, nonneg);
    require_each("measurement_noise.velocity_sigma_rad_s", p.velocity_sigma_rad_s, nonneg);
  }

  const Parameters& parameters() const noexcept { return p_; }

  /// True when any σ is non-zero.
  bool enabled() const noexcept {
    return (p_.position_sigma_rad.array() > Scalar(0)).any() ||
           (p_.velocity_sigma_rad_s.array() > Scalar(0)).any();
  }

  /// Restart the noise sequence from `seed`.
  void reseed(std::uint64_t seed) noexcept {
    p_.seed = seed;
    rng_.seed(seed);
    has_spare_ = false;
  }

  /// Measured θ and θ̇: true values plus N(0, σ²) per component. Draws four
  /// deviates per call (order: θ_hip, θ_knee, θ̇_hip, θ̇_knee), even where σ = 0,
  /// so the sequence does not depend on which σ are set.
  void apply(const Vector2& q, const Vector2& dq, Vector2& q_measured,
             Vector2& dq_measured) noexcept {
    Vector2 nq, ndq;
    nq[0] = standard_normal();
    nq[1] = standard_normal();
    ndq[0] = standard_normal();
    ndq[1] = standard_normal();
    q_measured = q + p_.position_sigma_rad.cwiseProduct(nq);
    dq_measured = dq + p_.velocity_sigma_rad_s.cwiseProduct(ndq);
  }

  /// One N(0, 1) deviate (double precision internally).
  Scalar standard_normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return static_cast<Scalar>(spare_);
    }
    // u1 in (0, 1], u2 in [0, 1): 53 random bits each.
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * kPi<double> * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return static_cast<Scalar>(r * std::cos(a));
  }

 private:
  Parameters p_;
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace rlc
