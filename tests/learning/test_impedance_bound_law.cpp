// Impedance-bound law (eq. 12) against closed-form and independently computed
// solutions of dL/dt = ψ(a − h L).
#include <gtest/gtest.h>

#include <rlc/learning/learning.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

namespace {

template <typename T>
class ImpedanceTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ImpedanceTyped, Scalars);

template <typename S>
using V4 = Eigen::Matrix<S, 4, 1>;

TYPED_TEST(ImpedanceTyped, RegressorIsEq11) {
  using S = TypeParam;
  const Eigen::Matrix<S, 2, 1> v(S(3), S(-4)), vr(S(1), S(1)), ar(S(-6), S(8));
  const auto phi = rlc::impedance_regressor<S, 2>(v, vr, ar);
  EXPECT_NEAR(double(phi[0]), 1.0, 1e-7);
  EXPECT_NEAR(double(phi[1]), 5.0, 1e-6);                   // ‖(3,−4)‖
  EXPECT_NEAR(double(phi[2]), 5.0 * std::sqrt(2.0), 1e-5);  // ‖θ̇‖‖θ̇_r‖
  EXPECT_NEAR(double(phi[3]), 10.0, 1e-6);                  // ‖(−6, 8)‖
}

// Constant a = ‖e_s‖Φ and constant h: L(t) = a/h + (L0 − a/h) e^{−ψ h t}.
// ψ h dt = 4e-4 and 4e-8: both the expm1 and the series branch of the step.
TYPED_TEST(ImpedanceTyped, ConstantInputsMatchTheClosedForm) {
  using S = TypeParam;
  for (const double psi : {0.8, 8e-5}) {
    const double h = 0.5, es = 0.7, dt = 1e-3;
    const double phi[4] = {1, 2, 0.5, 3}, l0[4] = {0.1, 0, 2, 1};
    rlc::ImpedanceBoundConfig<S> cfg;
    cfg.psi = S(psi);
    cfg.l_initial << S(l0[0]), S(l0[1]), S(l0[2]), S(l0[3]);
    rlc::ImpedanceBoundLaw<S, rlc::ConstantSchedule<S>> law(cfg, rlc::ConstantSchedule<S>{S(h)});
    const V4<S> phi_v{S(phi[0]), S(phi[1]), S(phi[2]), S(phi[3])};
    const double tol = std::is_same_v<S, float> ? 2e-4 : 1e-11;
    for (int k = 1; k <= 5000; ++k) {
      ASSERT_EQ(law.update(S(es), phi_v, S((k - 1) * dt), S(dt)), rlc::LearnerStatus::kOk);
      if (k % 500 == 0) {
        const double t = k * dt;
        for (int c = 0; c < 4; ++c) {
          const double a = es * phi[c];
          // −expm1 keeps the small-ψ oracle accurate: (a/h)(1 − e^{−ψht}) + L0 e^{−ψht}.
          const double decay = std::exp(-psi * h * t);
          const double exact = l0[c] * decay - (a / h) * std::expm1(-psi * h * t);
          EXPECT_NEAR(double(law.estimate()[c]), exact, tol * (1 + std::abs(exact)))
              << "psi = " << psi << ", t = " << t << ", component " << c;
        }
      }
    }
  }
}

// h = 0: the pure integrator L(t) = L0 + ψ a t.
TYPED_TEST(ImpedanceTyped, ZeroScheduleIsThePureIntegrator) {
  using S = TypeParam;
  rlc::ImpedanceBoundConfig<S> cfg;
  cfg.psi = S(0.25);
  rlc::ImpedanceBoundLaw<S, rlc::ConstantSchedule<S>> law(cfg, rlc::ConstantSchedule<S>{S(0)});
  const V4<S> phi(S(1), S(2), S(3), S(4));
  for (int k = 0; k < 1000; ++k)
    ASSERT_EQ(law.update(S(2), phi, S(k * 1e-2), S(1e-2)), rlc::LearnerStatus::kOk);
  for (int c = 0; c < 4; ++c)
    EXPECT_NEAR(double(law.estimate()[c]), 0.25 * 2 * (c + 1) * 10.0, 1e-4 * (c + 1) * 10);
}

// Paper schedule h = 1/(1+t)², H(t) = ∫₀ᵗ h = t/(1+t). For constant a the linear
// ODE has L(t) = e^{−ψH(t)} (L0 + ψ a ∫₀ᵗ e^{ψH(s)} ds); the integral by
// composite Simpson (independent of the law's step scheme).
//
// The law takes h at the middle of each period, h(t + dt/2). Taking it at the
// start or the end instead shifts ∫h by ≈ dt/2·(h(0) − h(T)): an error first
// order in dt, 7e-5 (relative) at dt = 1 ms over 10 s and 1.3e-3 at
// dt = 10 ms over 2 s. Both instances must see it:
//  - double: dt = 1 ms, T = 10 s; the midpoint scheme is second order
//    (9e-9 here), rounding negligible: tol 1e-7.
//  - float: its rounding grows with the number of steps N = T/dt, the
//    wrong-time error with dt, so fewer, longer steps separate them: dt = 10 ms,
//    T = 2 s, N = 200. Each step L + (e^{−x} − 1)L + drive·Φ rounds ~4 times,
//    each ≤ ε/2 of |L|, ε = 2^-23 = 1.19e-7: even if every rounding pushes the
//    same way, N·4·ε/2 = 4.8e-5; the scheme's own O(dt²) error at 10 ms is
//    2e-6 (what the double computes at that step). tol 1e-4 covers both with
//    2× to spare and is 13× below the 1.3e-3 of h taken at t or t + dt.
TYPED_TEST(ImpedanceTyped, PaperScheduleMatchesTheExactLinearOdeSolution) {
  using S = TypeParam;
  constexpr bool is_float = std::is_same_v<S, float>;
  const double psi = 0.5, es = 1.3, dt = is_float ? 1e-2 : 1e-3, t_end = is_float ? 2 : 10;
  const double phi[4] = {1, 0.4, 2.5, 0.8}, l0[4] = {0.5, 0, 0.2, 3};
  rlc::ImpedanceBoundConfig<S> cfg;
  cfg.psi = S(psi);
  cfg.l_initial << S(l0[0]), S(l0[1]), S(l0[2]), S(l0[3]);
  rlc::ImpedanceBoundLaw<S> law(cfg);  // default schedule: the paper's
  const V4<S> phi_v{S(phi[0]), S(phi[1]), S(phi[2]), S(phi[3])};
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k)
    ASSERT_EQ(law.update(S(es), phi_v, S(k * dt), S(dt)), rlc::LearnerStatus::kOk);

  auto H = [](double t) { return t / (1 + t); };
  const int m = 200000;  // Simpson intervals (even)
  const double step = t_end / m;
  double integral = 0;
  for (int i = 0; i <= m; ++i) {
    const double w = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
    integral += w * std::exp(psi * H(i * step));
  }
  integral *= step / 3;
  const double tol = is_float ? 1e-4 : 1e-7;  // see above
  for (int c = 0; c < 4; ++c) {
    const double exact = std::exp(-psi * H(t_end)) * (l0[c] + psi * es * phi[c] * integral);
    EXPECT_NEAR(double(law.estimate()[c]), exact, tol * (1 + exact)) << "component " << c;
  }
}

TYPED_TEST(ImpedanceTyped, EstimateStaysWithinTheBound) {
  using S = TypeParam;
  rlc::ImpedanceBoundConfig<S> cfg;
  cfg.psi = S(5);
  cfg.l_max << S(0.5), S(1), S(2), S(0.25);
  rlc::ImpedanceBoundLaw<S> law(cfg);
  const V4<S> phi(S(1), S(3), S(2), S(5));
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(law.update(S(4), phi, S(k * 1e-3), S(1e-3)), rlc::LearnerStatus::kOk);
    for (int c = 0; c < 4; ++c) {
      ASSERT_GE(law.estimate()[c], S(0));
      ASSERT_LE(law.estimate()[c], cfg.l_max[c]);
    }
  }
  EXPECT_EQ(law.estimate(), cfg.l_max);  // the drive exceeds the leakage: pinned at L̄
  EXPECT_NEAR(double(law.bound_nm(phi)), 0.5 + 3 + 4 + 1.25, 1e-5);
  EXPECT_EQ(law.set_estimate(V4<S>(S(0.6), S(0), S(0), S(0))), rlc::LearnerStatus::kOutOfBounds);
  EXPECT_EQ(law.set_estimate(V4<S>(S(-0.1), S(0), S(0), S(0))), rlc::LearnerStatus::kOutOfBounds);
  EXPECT_EQ(law.estimate(), cfg.l_max);
  EXPECT_EQ(law.set_estimate(V4<S>(S(0.1), S(0.2), S(0.3), S(0.2))), rlc::LearnerStatus::kOk);
  law.reset();
  EXPECT_EQ(law.estimate(), V4<S>::Zero());
}

TYPED_TEST(ImpedanceTyped, BadInputsAndFreezeChangeNothing) {
  using S = TypeParam;
  rlc::ImpedanceBoundConfig<S> cfg;
  cfg.psi = S(0.3);
  rlc::ImpedanceBoundLaw<S> law(cfg);
  const V4<S> phi(S(1), S(2), S(3), S(4));
  ASSERT_EQ(law.update(S(1), phi, S(0), S(1e-3)), rlc::LearnerStatus::kOk);
  const V4<S> before = law.estimate();
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  EXPECT_EQ(law.update(nan, phi, S(0), S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(law.update(S(-1), phi, S(0), S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(law.update(S(1), V4<S>(S(1), inf, S(0), S(0)), S(0), S(1e-3)),
            rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(law.update(S(1), phi, nan, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(law.update(S(1), phi, S(0), S(0)), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(law.update(S(1), phi, S(0), S(-1)), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(law.update(S(1), phi, S(0), nan), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(law.update(S(1), phi, S(-0.5), S(1e-3)), rlc::LearnerStatus::kInvalidInput);  // t < 0
  EXPECT_EQ(law.update(S(1), phi, inf, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  law.freeze();
  EXPECT_EQ(law.update(S(1), phi, S(0), S(1e-3)), rlc::LearnerStatus::kFrozen);
  EXPECT_EQ(std::memcmp(before.data(), law.estimate().data(), sizeof(S) * 4), 0);
  law.resume();
  EXPECT_EQ(law.update(S(1), phi, S(0), S(1e-3)), rlc::LearnerStatus::kOk);
  EXPECT_NE(law.estimate(), before);
}

TEST(ImpedanceConfig, ErrorsNameFieldAndValue) {
  auto expect_error = [](rlc::ImpedanceBoundConfig<double> c, const std::string& field,
                         const std::string& value) {
    try {
      rlc::ImpedanceBoundLaw<double> law(c);
      ADD_FAILURE() << "no ConfigError for " << field;
    } catch (const rlc::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(field), std::string::npos) << what;
      EXPECT_NE(what.find(value), std::string::npos) << what;
    }
  };
  rlc::ImpedanceBoundConfig<double> c;
  c.psi = -2;
  expect_error(c, "impedance.psi", "-2");
  c = {};
  c.l_max[2] = std::nan("");
  expect_error(c, "impedance.l_max[2]", "nan");
  c = {};
  c.l_max[1] = 1;
  c.l_initial[1] = 1.5;
  expect_error(c, "impedance.l_initial[1]", "1.5");
}

TYPED_TEST(ImpedanceTyped, UpdateAllocatesNothing) {
  using S = TypeParam;
  rlc::ImpedanceBoundLaw<S> law(rlc::ImpedanceBoundConfig<S>{});
  const V4<S> phi(S(1), S(2), S(3), S(4));
  static_assert(noexcept(law.update(S(0), phi, S(0), S(0))));
  rlc::test::AllocationCounter counter;
  int not_ok = 0;
  for (int k = 0; k < 10000; ++k)
    not_ok += law.update(S(0.1), phi, S(k * 1e-3), S(1e-3)) != rlc::LearnerStatus::kOk;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(not_ok, 0);
}

}  // namespace
