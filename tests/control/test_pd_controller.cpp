// PD baseline: torque by hand, and equality with RLC's linear feedback under
// pd_gains_matching (the fairness argument of the comparison).
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "hand_oracles.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

namespace {

template <typename T>
class PdTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PdTyped, Scalars);

template <typename S>
using Traj = rlc::JointTrajectory<S, 2, 8>;

template <typename S>
double tol() {
  return std::is_same_v<S, float> ? 2e-3 : 1e-9;
}

template <typename S>
rlc::ControlInput<S, 2> random_input(std::mt19937& rng) {
  std::uniform_real_distribution<double> phase(0, 1), speed(0.5, 1.5), dq(-0.3, 0.3), dv(-1, 1);
  rlc::ControlInput<S, 2> in;
  in.phase = S(phase(rng));
  in.speed_factor = S(speed(rng));
  in.time_s = S(2);
  in.dt_s = S(1e-3);
  const auto d = rlc::test::paper_gait_by_hand(double(in.phase), double(in.speed_factor));
  for (int i = 0; i < 2; ++i) {
    in.position_rad[i] = S(d.position[i] + dq(rng));
    in.velocity_rad_s[i] = S(d.velocity[i] + dv(rng));
  }
  return in;
}

TYPED_TEST(PdTyped, TorqueIsMinusKpEfMinusKdDefByHand) {
  using S = TypeParam;
  rlc::PdGains<S, 2> g;
  g.kp << S(30), S(12);
  g.kd << S(20), S(4);
  g.tau_max_nm << S(1e3), S(5);
  rlc::PdController<S, 2, Traj<S>> pd(rlc::presets::paper_gait<S>(), g);
  std::mt19937 rng(1);
  int saturated = 0;
  for (int t = 0; t < 500; ++t) {
    const auto in = random_input<S>(rng);
    const auto d = rlc::test::paper_gait_by_hand(double(in.phase), double(in.speed_factor));
    const auto out = pd.update(in);
    for (int i = 0; i < 2; ++i) {
      const double ef = double(in.position_rad[i]) - d.position[i];
      const double def = double(in.velocity_rad_s[i]) - d.velocity[i];
      const double raw = -double(g.kp[i]) * ef - double(g.kd[i]) * def;
      const double lim = double(g.tau_max_nm[i]);
      const double tau = std::clamp(raw, -lim, lim);
      EXPECT_NEAR(double(out.torque_nm[i]), tau, tol<S>() * (1 + std::abs(tau)));
      const bool sat = out.saturated[static_cast<std::size_t>(i)];
      if (std::abs(raw) > lim * (1 + 1e-4)) {
        EXPECT_TRUE(sat);
      }
      if (std::abs(raw) < lim * (1 - 1e-4)) {
        EXPECT_FALSE(sat);
      }
      EXPECT_NEAR(double(out.e_f_rad[i]), ef, 1e-5);
    }
    const bool any = out.saturated[0] || out.saturated[1];
    EXPECT_EQ(out.status, any ? rlc::ControlStatus::kSaturated : rlc::ControlStatus::kOk);
    saturated += any;
  }
  EXPECT_GT(saturated, 0);
  EXPECT_LT(saturated, 500);
}

// PD with K_p' = K_p + K_s Λ, K_d = K_s equals RLC with nothing learned (k̂ = 0,
// L̂ = 0, learning frozen): the comparison isolates what learning adds.
TYPED_TEST(PdTyped, MatchingGainsReproduceRlcLinearFeedback) {
  using S = TypeParam;
  auto g = rlc::presets::paper_table2<S>();
  g.lambda << S(1.5), S(0.7);
  g.kp << S(10), S(7);
  g.ks << S(20), S(12);
  g.tau_max_nm << S(15), S(15);
  rlc::RepetitiveLearningController<S, 2, Traj<S>> rlc_ctrl(rlc::presets::paper_gait<S>(), g);
  rlc_ctrl.freeze_learning();
  rlc::PdController<S, 2, Traj<S>> pd(rlc::presets::paper_gait<S>(), rlc::pd_gains_matching(g));
  std::mt19937 rng(2);
  for (int t = 0; t < 500; ++t) {
    const auto in = random_input<S>(rng);
    const auto a = rlc_ctrl.update(in);
    const auto b = pd.update(in);
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(double(a.torque_nm[i]), double(b.torque_nm[i]),
                  tol<S>() * (1 + std::abs(double(b.torque_nm[i]))));
    EXPECT_EQ(a.saturated, b.saturated);
  }
}

TYPED_TEST(PdTyped, BadInputsGiveSafeTorque) {
  using S = TypeParam;
  rlc::PdController<S, 2, Traj<S>> pd(rlc::presets::paper_gait<S>(), rlc::PdGains<S, 2>{});
  std::mt19937 rng(3);
  const auto good = random_input<S>(rng);
  auto in = good;
  in.velocity_rad_s[1] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(pd.update(in).status, rlc::ControlStatus::kInvalidInput);
  EXPECT_EQ(pd.update(in).torque_nm, (Eigen::Matrix<S, 2, 1>::Zero()));
  in = good;
  in.dt_s = S(0);
  EXPECT_EQ(pd.update(in).status, rlc::ControlStatus::kInvalidStep);
  in = good;
  in.position_rad[0] += S(2);
  const auto out = pd.update(in);
  EXPECT_EQ(out.status, rlc::ControlStatus::kTrackingErrorLimit);
  EXPECT_EQ(out.torque_nm, (Eigen::Matrix<S, 2, 1>::Zero()));
  EXPECT_EQ(pd.update(good).status, rlc::ControlStatus::kOk);
}

TEST(PdConfig, ErrorsNameFieldAndValue) {
  rlc::PdGains<double, 2> g;
  g.kd[0] = -2;
  try {
    rlc::PdController<double, 2, Traj<double>> pd(rlc::presets::paper_gait<double>(), g);
    ADD_FAILURE() << "no ConfigError";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pd.kd[0] = -2"), std::string::npos) << e.what();
  }
}

}  // namespace
