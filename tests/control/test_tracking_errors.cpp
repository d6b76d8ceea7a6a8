#include <gtest/gtest.h>

#include <rlc/control/control.hpp>

#include <random>

namespace {

template <typename T>
class ErrorsTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ErrorsTyped, Scalars);

// Eqs. (4)–(7) written out per joint.
TYPED_TEST(ErrorsTyped, MatchEquations4To7) {
  using S = TypeParam;
  using V = Eigen::Matrix<S, 3, 1>;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2, 2), pos(0.1, 5);
  for (int t = 0; t < 200; ++t) {
    rlc::TrajectoryPoint<S, 3> d;
    V q, dq, lambda;
    for (int i = 0; i < 3; ++i) {
      d.position[i] = S(u(rng));
      d.velocity[i] = S(u(rng));
      d.acceleration[i] = S(u(rng));
      q[i] = S(u(rng));
      dq[i] = S(u(rng));
      lambda[i] = S(pos(rng));
    }
    const auto e = rlc::compute_tracking_errors<S, 3>(q, dq, d, lambda);
    for (int i = 0; i < 3; ++i) {
      const double ef = double(q[i]) - double(d.position[i]);
      const double def = double(dq[i]) - double(d.velocity[i]);
      const double l = double(lambda[i]);
      EXPECT_NEAR(double(e.e_f[i]), ef, 1e-5);
      EXPECT_NEAR(double(e.de_f[i]), def, 1e-5);
      EXPECT_NEAR(double(e.dtheta_r[i]), double(d.velocity[i]) - l * ef, 1e-4);
      EXPECT_NEAR(double(e.ddtheta_r[i]), double(d.acceleration[i]) - l * def, 1e-4);
      EXPECT_NEAR(double(e.e_s[i]), double(dq[i]) - (double(d.velocity[i]) - l * ef), 1e-4);
    }
  }
}

}  // namespace
