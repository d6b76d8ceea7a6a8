#include <gtest/gtest.h>

#include <rlc/sim/rk4.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <type_traits>

namespace {

template <typename T>
class Rk4Typed : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Rk4Typed, Scalars);

TYPED_TEST(Rk4Typed, ExactForCubicTimeDependence) {
  // ẋ = polynomial of degree 3 in t: RK4 reduces to Simpson's rule, exact.
  using S = TypeParam;
  using State = Eigen::Matrix<S, 2, 1>;
  const auto f = [](S t, const State&) {
    return State(S(1) + S(2) * t - S(3) * t * t + S(4) * t * t * t, S(-0.5) * t * t * t);
  };
  const auto exact = [](double t) {
    return Eigen::Vector2d(t + t * t - t * t * t + t * t * t * t, -0.125 * t * t * t * t);
  };
  State x = State::Zero();
  const S dt = S(0.125);
  for (int k = 0; k < 16; ++k) x = rlc::rk4_step(f, x, S(k) * dt, dt);
  const double tol = std::is_same_v<S, float> ? 1e-5 : 1e-13;
  EXPECT_NEAR(double(x[0]), exact(2.0)[0], tol);
  EXPECT_NEAR(double(x[1]), exact(2.0)[1], tol);
}

TEST(Rk4, FourthOrderConvergenceOnHarmonicOscillator) {
  // ẍ = −x from (1, 0): x(t) = cos t. Halving dt divides the error by ≈ 16.
  using State = Eigen::Vector2d;
  const auto f = [](double, const State& x) { return State(x[1], -x[0]); };
  const auto error_at = [&](int steps) {
    State x(1.0, 0.0);
    const double dt = 2.0 / steps;
    for (int k = 0; k < steps; ++k) x = rlc::rk4_step(f, x, k * dt, dt);
    return std::hypot(x[0] - std::cos(2.0), x[1] + std::sin(2.0));
  };
  const double e1 = error_at(20), e2 = error_at(40), e3 = error_at(80);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.1);
  EXPECT_NEAR(std::log2(e2 / e3), 4.0, 0.1);
  // One step against the Taylor polynomial of exp(λ dt) to 4th order.
  using S1 = Eigen::Matrix<double, 1, 1>;
  const double lambda = -3.0, dt = 0.1;
  const auto g = [&](double, const S1& x) { return S1(lambda * x[0]); };
  const double z = lambda * dt;
  EXPECT_NEAR(rlc::rk4_step(g, S1(1.0), 0.0, dt)[0],
              1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24, 1e-15);
}

TEST(Rk4, DoesNotAllocateForFixedSizeState) {
  using State = Eigen::Matrix<double, 4, 1>;
  const auto f = [](double t, const State& x) {
    State d;
    d << x[2], x[3], -std::sin(x[0]) + std::cos(t), -x[1];
    return d;
  };
  State x(0.1, 0.2, 0.0, 0.0);
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) x = rlc::rk4_step(f, x, k * 1e-3, 1e-3);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(x.allFinite());
}

}  // namespace
