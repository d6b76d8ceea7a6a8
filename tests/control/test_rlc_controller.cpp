// RLC controller (eq. 19): torque against a hand evaluation, saturation and
// anti-windup, faults, configuration errors, presets, allocation.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"
#include "hand_oracles.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

namespace {

template <typename T>
class RlcTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RlcTyped, Scalars);

template <typename S>
using Traj = rlc::JointTrajectory<S, 2, 8>;
template <typename S, int N>
using RlcFixed = rlc::RepetitiveLearningController<S, 2, Traj<S>, rlc::PeriodicHatBasis<S, N>>;
template <typename S>
using RlcDyn = rlc::RepetitiveLearningController<S, 2, Traj<S>>;
template <typename S>
using Pd = rlc::PdController<S, 2, Traj<S>>;

template <typename S>
double tol() {
  return std::is_same_v<S, float> ? 2e-3 : 1e-9;
}

template <typename Matrix>
bool bit_identical(const Matrix& a, const Matrix& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(),
                     sizeof(typename Matrix::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

template <typename S>
rlc::RlcGains<S, 2> uneven_gains(int n) {
  auto g = rlc::presets::paper_table2<S>();
  g.lambda << S(1.5), S(0.7);
  g.kp << S(10), S(7);
  g.ks << S(20), S(12);
  g.basis_size = n;
  g.psi = S(0.01);
  return g;
}

// Random input near the gait: θ = θ_e + δ, θ̇ = θ̇_e + δ'.
template <typename S>
rlc::ControlInput<S, 2> random_input(std::mt19937& rng) {
  std::uniform_real_distribution<double> phase(0, 1), speed(0.5, 1.5), dq(-0.3, 0.3), dv(-1, 1),
      t(0, 100);
  rlc::ControlInput<S, 2> in;
  in.phase = S(phase(rng));
  in.speed_factor = S(speed(rng));
  in.time_s = S(t(rng));
  in.dt_s = S(1e-3);
  const auto d = rlc::test::paper_gait_by_hand(double(in.phase), double(in.speed_factor));
  for (int i = 0; i < 2; ++i) {
    in.position_rad[i] = S(d.position[i] + dq(rng));
    in.velocity_rad_s[i] = S(d.velocity[i] + dv(rng));
  }
  return in;
}

// τ = −K_p e_f − K_s e_s + g( Σ_j k̂_j ξ_j(φ) − r(e_s) L̂ᵀΦ ), all by hand.
template <typename Controller>
void check_eq19(Controller& c, std::mt19937& rng, int samples) {
  using S = typename Controller::Vector::Scalar;
  const auto& g = c.gains();
  const int n = g.basis_size;
  std::uniform_real_distribution<double> k(-3, 3), l(0, 0.5);
  int compared = 0;
  for (int t = 0; t < samples; ++t) {
    Eigen::Matrix<S, 2, Eigen::Dynamic> k_hat(2, n);
    for (int j = 0; j < n; ++j) k_hat.col(j) << S(k(rng)), S(k(rng));
    ASSERT_EQ(c.disturbance_learner().import_coefficients(k_hat), rlc::LearnerStatus::kOk);
    const Eigen::Matrix<S, 4, 1> l_hat{S(l(rng)), S(l(rng)), S(l(rng)), S(l(rng))};
    ASSERT_EQ(c.impedance_law().set_estimate(l_hat), rlc::LearnerStatus::kOk);
    const auto in = random_input<S>(rng);
    const auto d = rlc::test::paper_gait_by_hand(double(in.phase), double(in.speed_factor));

    double ef[2], def[2], es[2], vr[2], ar[2];
    for (int i = 0; i < 2; ++i) {
      const double lam = double(g.lambda[i]);
      ef[i] = double(in.position_rad[i]) - d.position[i];
      def[i] = double(in.velocity_rad_s[i]) - d.velocity[i];
      vr[i] = d.velocity[i] - lam * ef[i];
      ar[i] = d.acceleration[i] - lam * def[i];
      es[i] = double(in.velocity_rad_s[i]) - vr[i];
    }
    const double v = std::hypot(double(in.velocity_rad_s[0]), double(in.velocity_rad_s[1]));
    const double phi[4] = {1, v, v * std::hypot(vr[0], vr[1]), std::hypot(ar[0], ar[1])};
    double lt_phi = 0;
    for (int m = 0; m < 4; ++m) lt_phi += double(l_hat[m]) * phi[m];
    const auto out = c.update(in);
    ASSERT_FALSE(rlc::is_fault(out.status));
    bool near_switch = false;
    for (int i = 0; i < 2; ++i) {
      double d_hat = 0;
      for (int j = 0; j < n; ++j)
        d_hat += double(k_hat(i, j)) * rlc::test::hat_by_hand(j, n, double(in.phase));
      double r;
      if (g.robust == rlc::RobustTerm::kSign) {
        r = es[i] > 0 ? 1 : -1;
        near_switch = near_switch || std::abs(es[i]) < 1e-3;
      } else {
        r = std::clamp(es[i] / double(g.boundary_layer_rad_s), -1.0, 1.0);
      }
      const double tau = -double(g.kp[i]) * ef[i] - double(g.ks[i]) * es[i] +
                         double(c.guidance()) * (d_hat - r * lt_phi);
      if (near_switch) continue;
      EXPECT_NEAR(double(out.torque_nm[i]), tau, tol<S>() * (1 + std::abs(tau)))
          << "joint " << i << " sample " << t;
      EXPECT_NEAR(double(out.e_s_rad_s[i]), es[i], tol<S>() * (1 + std::abs(es[i])));
      EXPECT_NEAR(double(out.disturbance_nm[i]), d_hat, tol<S>() * (1 + std::abs(d_hat)));
      ++compared;
    }
    EXPECT_NEAR(double(out.robust_bound_nm), lt_phi, tol<S>() * (1 + lt_phi));
  }
  EXPECT_GT(compared, samples);  // most samples compared on both joints
}

TYPED_TEST(RlcTyped, TorqueEqualsEq19ByHandWithSign) {
  using S = TypeParam;
  std::mt19937 rng(7);
  RlcFixed<S, 20> c(rlc::presets::paper_gait<S>(), uneven_gains<S>(20));
  check_eq19(c, rng, 300);
  ASSERT_EQ(c.set_guidance(S(0.4)), rlc::ControlStatus::kOk);
  check_eq19(c, rng, 100);
}

TYPED_TEST(RlcTyped, TorqueEqualsEq19ByHandWithBoundaryLayer) {
  using S = TypeParam;
  std::mt19937 rng(8);
  auto g = uneven_gains<S>(13);
  g.robust = rlc::RobustTerm::kBoundaryLayer;
  g.boundary_layer_rad_s = S(0.5);  // wide: many samples inside the layer
  g.guidance = S(0.75);
  RlcDyn<S> c(rlc::presets::paper_gait<S>(), g);
  check_eq19(c, rng, 300);
  ASSERT_EQ(c.set_guidance(S(0)), rlc::ControlStatus::kOk);
  check_eq19(c, rng, 50);
  EXPECT_EQ(c.set_guidance(S(1.01)), rlc::ControlStatus::kInvalidInput);
  EXPECT_EQ(c.set_guidance(std::numeric_limits<S>::quiet_NaN()), rlc::ControlStatus::kInvalidInput);
  EXPECT_EQ(c.guidance(), S(0));
}

// The controller integrates the two laws with its e_s, the phase rate
// speed·ω/2π, the period dt and the time: same as calling the laws directly.
TYPED_TEST(RlcTyped, LearningStepEqualsTheLawsCalledDirectly) {
  using S = TypeParam;
  const auto g = uneven_gains<S>(20);
  RlcFixed<S, 20> c(rlc::presets::paper_gait<S>(), g);
  rlc::PeriodicDisturbanceLearner<S, 2, rlc::PeriodicHatBasis<S, 20>> learner(
      rlc::PeriodicHatBasis<S, 20>(), g.learner_config());
  rlc::ImpedanceBoundLaw<S> law(g.impedance_config());
  std::mt19937 rng(9);
  for (int t = 0; t < 200; ++t) {
    const auto in = random_input<S>(rng);
    const auto out = c.update(in);
    ASSERT_EQ(out.status, rlc::ControlStatus::kOk);
    const S rate = in.speed_factor * S(2.094) / (S(2) * rlc::kPi<S>);
    ASSERT_EQ(learner.update(in.phase, rate, out.e_s_rad_s, in.dt_s), rlc::LearnerStatus::kOk);
    const auto e = rlc::compute_tracking_errors<S, 2>(
        in.position_rad, in.velocity_rad_s, c.trajectory().at_phase(in.phase, in.speed_factor),
        g.lambda);
    ASSERT_EQ(law.update(out.e_s_rad_s.norm(),
                         rlc::impedance_regressor<S, 2>(in.velocity_rad_s, e.dtheta_r, e.ddtheta_r),
                         in.time_s, in.dt_s),
              rlc::LearnerStatus::kOk);
  }
  const Eigen::Matrix<S, 2, 20> diff =
      c.disturbance_learner().coefficients() - learner.coefficients();
  EXPECT_LE(double(diff.cwiseAbs().maxCoeff()),
            1e-5 * (1 + double(learner.coefficients().cwiseAbs().maxCoeff())));
  EXPECT_GT(learner.coefficients().cwiseAbs().maxCoeff(), S(0));
  for (int m = 0; m < 4; ++m)
    EXPECT_NEAR(double(c.impedance_law().estimate()[m]), double(law.estimate()[m]),
                1e-5 * (1 + double(law.estimate()[m])));
  EXPECT_GT(law.estimate().maxCoeff(), S(0));
}

TYPED_TEST(RlcTyped, SaturationClipsTorqueAndFreezesLearningThere) {
  using S = TypeParam;
  auto g = uneven_gains<S>(20);
  g.tau_max_nm << S(2), S(1000);
  g.psi = S(1);
  RlcDyn<S> c(rlc::presets::paper_gait<S>(), g);
  rlc::ControlInput<S, 2> in;
  in.phase = S(0.3);
  in.dt_s = S(1e-3);
  in.time_s = S(1);
  const auto d = c.trajectory().at_phase(in.phase, S(1));
  in.position_rad = d.position + Eigen::Matrix<S, 2, 1>(S(0.5), S(0.2));
  in.velocity_rad_s = d.velocity;
  const auto k_before = c.disturbance_learner().coefficients();
  const auto l_before = c.impedance_law().estimate();
  const auto out = c.update(in);
  EXPECT_EQ(out.status, rlc::ControlStatus::kSaturated);
  EXPECT_TRUE(out.saturated[0]);
  EXPECT_FALSE(out.saturated[1]);
  EXPECT_EQ(out.torque_nm[0], S(-2));  // −K_p e_f − K_s e_s < −2 at e_f = +0.5
  EXPECT_GT(std::abs(out.torque_nm[1]), S(1));
  const auto& k = c.disturbance_learner().coefficients();
  EXPECT_TRUE(
      bit_identical(Eigen::Matrix<S, 1, -1>(k.row(0)), Eigen::Matrix<S, 1, -1>(k_before.row(0))));
  EXPECT_FALSE(
      bit_identical(Eigen::Matrix<S, 1, -1>(k.row(1)), Eigen::Matrix<S, 1, -1>(k_before.row(1))));
  EXPECT_TRUE(bit_identical(l_before, c.impedance_law().estimate()));

  g.freeze_learning_on_saturation = false;  // no anti-windup: everything learns
  RlcDyn<S> free(rlc::presets::paper_gait<S>(), g);
  const auto out2 = free.update(in);
  EXPECT_EQ(out2.status, rlc::ControlStatus::kSaturated);
  EXPECT_NE(free.disturbance_learner().coefficients().row(0).cwiseAbs().maxCoeff(), S(0));
  EXPECT_NE(free.impedance_law().estimate(), l_before);
}

TYPED_TEST(RlcTyped, FreezeKeepsLearnedStateAndReportsFrozen) {
  using S = TypeParam;
  RlcDyn<S> c(rlc::presets::paper_gait<S>(), uneven_gains<S>(20));
  std::mt19937 rng(3);
  for (int t = 0; t < 50; ++t) ASSERT_FALSE(rlc::is_fault(c.update(random_input<S>(rng)).status));
  const auto k = c.disturbance_learner().coefficients();
  const auto l = c.impedance_law().estimate();
  c.freeze_learning();
  EXPECT_TRUE(c.learning_frozen());
  for (int t = 0; t < 50; ++t)
    EXPECT_EQ(c.update(random_input<S>(rng)).status, rlc::ControlStatus::kFrozen);
  EXPECT_TRUE(bit_identical(k, c.disturbance_learner().coefficients()));
  EXPECT_TRUE(bit_identical(l, c.impedance_law().estimate()));
  c.resume_learning();
  EXPECT_EQ(c.update(random_input<S>(rng)).status, rlc::ControlStatus::kOk);
  c.reset_learning();
  EXPECT_EQ(c.disturbance_learner().coefficients().cwiseAbs().maxCoeff(), S(0));
  EXPECT_EQ(c.impedance_law().estimate().maxCoeff(), S(0));
}

// Twin controllers: A also receives every kind of bad input; each must give the
// fault status, zero torque and zero diagnostics, and leave k̂, L̂ bit-identical,
// so A and B stay bit-identical throughout.
TYPED_TEST(RlcTyped, BadInputsGiveSafeTorqueAndLeaveLearnedStateBitIdentical) {
  using S = TypeParam;
  auto g = uneven_gains<S>(20);
  g.psi = S(1);
  RlcFixed<S, 20> a(rlc::presets::paper_gait<S>(), g), b(rlc::presets::paper_gait<S>(), g);
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  std::mt19937 rng(4);
  using Status = rlc::ControlStatus;
  for (int t = 0; t < 40; ++t) {
    const auto good = random_input<S>(rng);
    struct Case {
      rlc::ControlInput<S, 2> in;
      Status expected;
    };
    std::vector<Case> cases;
    auto add = [&](auto mutate, Status s) {
      auto in = good;
      mutate(in);
      cases.push_back({in, s});
    };
    for (int i = 0; i < 2; ++i) {
      add([&](auto& in) { in.position_rad[i] = nan; }, Status::kInvalidInput);
      add([&](auto& in) { in.position_rad[i] = inf; }, Status::kInvalidInput);
      add([&](auto& in) { in.velocity_rad_s[i] = -inf; }, Status::kInvalidInput);
      add([&](auto& in) { in.velocity_rad_s[i] = nan; }, Status::kInvalidInput);
      add([&](auto& in) { in.position_rad[i] += S(1.5); }, Status::kTrackingErrorLimit);
      add([&](auto& in) { in.position_rad[i] -= S(1.4); }, Status::kTrackingErrorLimit);
    }
    add([&](auto& in) { in.phase = nan; }, Status::kInvalidInput);
    add([&](auto& in) { in.time_s = inf; }, Status::kInvalidInput);
    add([&](auto& in) { in.time_s = S(-1); }, Status::kInvalidInput);
    add([&](auto& in) { in.speed_factor = S(-0.5); }, Status::kInvalidInput);
    add([&](auto& in) { in.speed_factor = nan; }, Status::kInvalidInput);
    add([&](auto& in) { in.dt_s = S(0); }, Status::kInvalidStep);
    add([&](auto& in) { in.dt_s = S(-1e-3); }, Status::kInvalidStep);
    add([&](auto& in) { in.dt_s = nan; }, Status::kInvalidStep);
    add([&](auto& in) { in.dt_s = inf; }, Status::kInvalidStep);
    add([&](auto& in) { in.dt_s = S(0.5); }, Status::kInvalidStep);          // > max_dt_s
    add([&](auto& in) { in.speed_factor = S(1e4); }, Status::kInvalidStep);  // > 1 cycle/step
    for (const auto& cs : cases) {
      const auto k = a.disturbance_learner().coefficients();
      const auto l = a.impedance_law().estimate();
      const auto out = a.update(cs.in);
      EXPECT_EQ(out.status, cs.expected);
      EXPECT_TRUE(rlc::is_fault(out.status));
      EXPECT_EQ(out.torque_nm, (Eigen::Matrix<S, 2, 1>::Zero()));
      EXPECT_EQ(out.e_s_rad_s, (Eigen::Matrix<S, 2, 1>::Zero()));
      EXPECT_EQ(out.disturbance_nm, (Eigen::Matrix<S, 2, 1>::Zero()));
      EXPECT_EQ(out.robust_bound_nm, S(0));
      EXPECT_TRUE(bit_identical(k, a.disturbance_learner().coefficients()));
      EXPECT_TRUE(bit_identical(l, a.impedance_law().estimate()));
    }
    const auto oa = a.update(good);
    const auto ob = b.update(good);
    ASSERT_EQ(oa.status, Status::kOk);
    EXPECT_TRUE(bit_identical(oa.torque_nm, ob.torque_nm));
  }
  EXPECT_TRUE(bit_identical(a.disturbance_learner().coefficients(),
                            b.disturbance_learner().coefficients()));
  EXPECT_TRUE(bit_identical(a.impedance_law().estimate(), b.impedance_law().estimate()));
  EXPECT_GT(a.impedance_law().estimate().maxCoeff(), S(0));
}

TYPED_TEST(RlcTyped, ClockOverloadEqualsExplicitInput) {
  using S = TypeParam;
  RlcDyn<S> a(rlc::presets::paper_gait<S>(), uneven_gains<S>(20));
  RlcDyn<S> b(rlc::presets::paper_gait<S>(), uneven_gains<S>(20));
  rlc::GaitPhaseClock<S> clock(S(2.094));
  ASSERT_EQ(clock.set_speed(S(1.2)), rlc::ClockStatus::kOk);
  for (int k = 0; k < 500; ++k) ASSERT_EQ(clock.advance(S(1e-3)), rlc::ClockStatus::kOk);
  const auto d = a.trajectory().at_phase(clock.phase(), clock.speed_factor());
  const Eigen::Matrix<S, 2, 1> q = d.position + Eigen::Matrix<S, 2, 1>(S(0.05), S(-0.02));
  const Eigen::Matrix<S, 2, 1> v = d.velocity;
  const auto oa = a.update(clock, q, v, S(1e-3));
  rlc::ControlInput<S, 2> in;
  in.phase = clock.phase();
  in.speed_factor = S(1.2);
  in.time_s = clock.elapsed_s();
  in.position_rad = q;
  in.velocity_rad_s = v;
  in.dt_s = S(1e-3);
  const auto ob = b.update(in);
  EXPECT_EQ(oa.status, rlc::ControlStatus::kOk);
  EXPECT_TRUE(bit_identical(oa.torque_nm, ob.torque_nm));
  EXPECT_TRUE(bit_identical(a.disturbance_learner().coefficients(),
                            b.disturbance_learner().coefficients()));
}

TYPED_TEST(RlcTyped, UpdateIsNoexceptAndAllocatesNothing) {
  using S = TypeParam;
  RlcFixed<S, 20> fixed(rlc::presets::paper_gait<S>(), uneven_gains<S>(20));
  auto g = rlc::presets::tuned_default<S>();
  g.basis_size = 1000;
  RlcDyn<S> dyn(rlc::presets::paper_gait<S>(), g);
  Pd<S> pd(rlc::presets::paper_gait<S>(), rlc::pd_gains_matching(uneven_gains<S>(20)));
  rlc::GaitPhaseClock<S> clock(S(2.094));
  const rlc::ControlInput<S, 2> in0{};
  const Eigen::Matrix<S, 2, 1> zero = Eigen::Matrix<S, 2, 1>::Zero();
  static_assert(noexcept(fixed.update(in0)));
  static_assert(noexcept(dyn.update(clock, zero, zero, S(1e-3))));
  static_assert(noexcept(pd.update(in0)));
  static_assert(noexcept(pd.update(clock, zero, zero, S(1e-3))));
  std::mt19937 rng(5);
  std::vector<rlc::ControlInput<S, 2>> inputs;
  for (int k = 0; k < 1000; ++k) inputs.push_back(random_input<S>(rng));
  inputs[10].dt_s = S(-1);  // a fault path too
  inputs[20].position_rad[0] = std::numeric_limits<S>::quiet_NaN();
  rlc::test::AllocationCounter counter;
  S sink = 0;
  int clock_not_ok = 0;
  for (int rep = 0; rep < 5; ++rep)
    for (const auto& in : inputs) {
      sink +=
          fixed.update(in).torque_nm[0] + dyn.update(in).torque_nm[1] + pd.update(in).torque_nm[0];
      sink += dyn.update(clock, in.position_rad, in.velocity_rad_s, in.dt_s).torque_nm[0];
      // inputs[10] has dt = -1: the clock refuses it, every other step is ok.
      clock_not_ok += clock.advance(in.dt_s) != rlc::ClockStatus::kOk;
    }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(clock_not_ok, 5);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(RlcConfig, ErrorsNameFieldAndValue) {
  using G = rlc::RlcGains<double, 2>;
  auto expect_error = [](G g, const std::string& field, const std::string& value) {
    try {
      RlcDyn<double> c(rlc::presets::paper_gait<double>(), g);
      ADD_FAILURE() << "no ConfigError for " << field;
    } catch (const rlc::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(field), std::string::npos) << what;
      EXPECT_NE(what.find(value), std::string::npos) << what;
    }
  };
  const G base = rlc::presets::paper_table2<double>();
  G g = base;
  g.kp[1] = -1;
  expect_error(g, "rlc.kp[1]", "-1");
  g = base;
  g.ks[0] = -20;
  expect_error(g, "rlc.ks[0]", "-20");
  g = base;
  g.lambda[0] = std::nan("");
  expect_error(g, "rlc.lambda[0]", "nan");
  g = base;
  g.basis_size = 0;
  expect_error(g, "rlc.basis_size", "0");
  g = base;
  g.theta = -5;
  expect_error(g, "rlc.theta", "-5");
  g = base;
  g.theta_per_function.assign(7, 1.0);
  expect_error(g, "rlc.theta_per_function.size", "7");
  g = base;
  g.k_max_nm[1] = 0;
  expect_error(g, "rlc.k_max_nm[1]", "0");
  g = base;
  g.psi = -1e-3;
  expect_error(g, "rlc.psi", "-0.001");
  g = base;
  g.robust = rlc::RobustTerm::kBoundaryLayer;
  g.boundary_layer_rad_s = 0;
  expect_error(g, "rlc.boundary_layer_rad_s", "0");
  g = base;
  g.guidance = 1.5;
  expect_error(g, "rlc.guidance", "1.5");
  g = base;
  g.tau_max_nm[0] = -3;
  expect_error(g, "rlc.tau_max_nm[0]", "-3");
  g = base;
  g.l_max[3] = 1;
  g.l_initial[3] = 2;
  expect_error(g, "rlc.l_initial[3]", "2");
  g = base;
  g.max_dt_s = 0;
  expect_error(g, "rlc.max_dt_s", "0");
  g = base;
  g.max_tracking_error_rad = -1;
  expect_error(g, "rlc.max_tracking_error_rad", "-1");
  // The sgn robust term does not need ε: a zero ε is accepted there.
  g = base;
  g.boundary_layer_rad_s = 0;
  EXPECT_NO_THROW((RlcDyn<double>(rlc::presets::paper_gait<double>(), g)));
  // Compile-time N must equal basis_size.
  g = base;
  g.basis_size = 10;
  try {
    RlcFixed<double, 20> c(rlc::presets::paper_gait<double>(), g);
    ADD_FAILURE() << "no ConfigError for the basis size";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rlc.basis_size = 10"), std::string::npos) << e.what();
  }
}

TEST(RlcPresets, PaperTable2IsExact) {
  const auto g = rlc::presets::paper_table2<double>();
  EXPECT_EQ(g.lambda, Eigen::Vector2d(1, 1));
  EXPECT_EQ(g.kp, Eigen::Vector2d(10, 10));
  EXPECT_EQ(g.ks, Eigen::Vector2d(20, 20));
  EXPECT_EQ(g.basis_size, 20);
  EXPECT_EQ(g.psi, 2e-7);
  EXPECT_EQ(g.theta, 5.0);
  EXPECT_TRUE(g.theta_per_function.empty());
  EXPECT_EQ(g.robust, rlc::RobustTerm::kSign);
  EXPECT_EQ(g.guidance, 1.0);
  EXPECT_TRUE(std::isinf(g.k_max_nm.minCoeff()) && std::isinf(g.tau_max_nm.minCoeff()) &&
              std::isinf(g.l_max.minCoeff()));
  EXPECT_NO_THROW(g.validate());
  // h = 1/(1+t)² is the default schedule of the controller.
  using C = RlcFixed<double, 20>;
  static_assert(std::is_same_v<C::ImpedanceLaw,
                               rlc::ImpedanceBoundLaw<double, rlc::InverseSquareSchedule<double>>>);
  const rlc::InverseSquareSchedule<double> h;
  EXPECT_DOUBLE_EQ(h(0.0), 1.0);
  EXPECT_DOUBLE_EQ(h(3.0), 1.0 / 16);
  // The PD baseline of Table 2: K_p' = K_p + K_s Λ = 30, K_d = K_s = 20.
  const auto pd = rlc::pd_gains_matching(g);
  EXPECT_EQ(pd.kp, Eigen::Vector2d(30, 30));
  EXPECT_EQ(pd.kd, Eigen::Vector2d(20, 20));
  const auto t = rlc::presets::tuned_default<float>();
  EXPECT_NO_THROW(t.validate());
  EXPECT_EQ(t.robust, rlc::RobustTerm::kBoundaryLayer);
  EXPECT_TRUE(std::isfinite(t.k_max_nm.maxCoeff()) && std::isfinite(t.tau_max_nm.maxCoeff()));
}

}  // namespace

// learning_lead_s: D̂ is read at φ + lead·speed·ω/2π (the phase at which the
// torque acts on a delayed loop), by hand from the hat functions.
TYPED_TEST(RlcTyped, LearningLeadReadsTheDisturbanceEstimateAhead) {
  using S = TypeParam;
  std::mt19937 rng(11);
  auto g = uneven_gains<S>(20);
  g.learning_lead_s = S(0.05);
  RlcFixed<S, 20> c(rlc::presets::paper_gait<S>(), g);
  std::uniform_real_distribution<double> k(-3, 3);
  Eigen::Matrix<S, 2, Eigen::Dynamic> k_hat(2, 20);
  for (int j = 0; j < 20; ++j) k_hat.col(j) << S(k(rng)), S(k(rng));
  ASSERT_EQ(c.disturbance_learner().import_coefficients(k_hat), rlc::LearnerStatus::kOk);
  c.freeze_learning();
  const double rate_hz = double(rlc::presets::kPaperOmegaRadS<double>) / (2 * M_PI);
  for (int t = 0; t < 200; ++t) {
    const auto in = random_input<S>(rng);
    double ahead = double(in.phase) + 0.05 * double(in.speed_factor) * rate_hz;
    ahead -= std::floor(ahead);
    const auto out = c.update(in);
    ASSERT_FALSE(rlc::is_fault(out.status));
    for (int i = 0; i < 2; ++i) {
      double d_hat = 0;
      for (int j = 0; j < 20; ++j)
        d_hat += double(k_hat(i, j)) * rlc::test::hat_by_hand(j, 20, ahead);
      EXPECT_NEAR(double(out.disturbance_nm[i]), d_hat, tol<S>() * (1 + std::abs(d_hat))) << t;
    }
  }
}

TEST(RlcGains, RefusesALearningLeadOutsideZeroToOneSecond) {
  auto g = rlc::presets::tuned_default<double>();
  for (double bad : {-1e-9, 1.0000001, std::numeric_limits<double>::quiet_NaN()}) {
    g.learning_lead_s = bad;
    try {
      g.validate();
      ADD_FAILURE() << bad;
    } catch (const rlc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("rlc.learning_lead_s"), std::string::npos) << e.what();
    }
  }
  g.learning_lead_s = 1.0;
  EXPECT_NO_THROW(g.validate());
}
