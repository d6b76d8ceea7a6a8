#include <gtest/gtest.h>

#include <rlc/model/model.hpp>
#include <rlc/sim/rk4.hpp>

#include "alloc_counter.hpp"
#include "reference_leg.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <type_traits>

namespace {

using rlc::test::ReferenceLeg;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

template <typename T>
class LegTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LegTyped, Scalars);

template <typename S>
constexpr bool kIsFloat = std::is_same_v<S, float>;

template <typename S>
using V2 = Eigen::Matrix<S, 2, 1>;

template <typename S>
V2<S> v2(double a, double b) {
  return V2<S>(static_cast<S>(a), static_cast<S>(b));
}

Eigen::Vector2d to_d(const V2<float>& v) {
  return v.cast<double>();
}
Eigen::Vector2d to_d(const V2<double>& v) {
  return v;
}

// Random state inside the range of motion (hip −30°…120°, knee 0°…120°).
struct RandomState {
  std::mt19937_64 rng{12345};
  std::uniform_real_distribution<double> hip{-30 * kDeg, 120 * kDeg};
  std::uniform_real_distribution<double> knee{0.0, 120 * kDeg};
  std::uniform_real_distribution<double> vel{-5.0, 5.0};
  std::uniform_real_distribution<double> trq{-50.0, 50.0};
  Eigen::Vector2d q() { return {hip(rng), knee(rng)}; }
  Eigen::Vector2d dq() { return {vel(rng), vel(rng)}; }
  Eigen::Vector2d tau() { return {trq(rng), trq(rng)}; }
};

TYPED_TEST(LegTyped, MassMatrixSymmetricPositiveDefiniteOverRangeOfMotion) {
  using S = TypeParam;
  const rlc::LegModel<S> leg(rlc::LegParameters<S>::default_scenario());
  double min_eig = 1e300;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 24; ++j) {
      const auto q = v2<S>((-30 + 5 * i) * kDeg, 5 * j * kDeg);
      const auto m = leg.mass_matrix(q);
      EXPECT_EQ(m(0, 1), m(1, 0));
      const Eigen::Matrix2d md = m.template cast<double>();
      const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(md).eigenvalues();
      min_eig = std::min(min_eig, ev.minCoeff());
      EXPECT_GT(ev.minCoeff(), 0.0) << "q=" << q.transpose();
      EXPECT_GT(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0), S(0));
    }
  // The lower bound on λ_min is well away from zero (about 0.05 kg·m² here).
  EXPECT_GT(min_eig, 0.01);
}

TYPED_TEST(LegTyped, MassMatrixMatchesKineticEnergyOfSegments) {
  using S = TypeParam;
  const auto params = rlc::LegParameters<S>::default_scenario();
  const rlc::LegModel<S> leg(params);
  const ReferenceLeg ref = ReferenceLeg::from(params);
  const double tol = kIsFloat<S> ? 2e-6 : 1e-8;  // kg·m²; M entries are 0.1–0.6
  RandomState rs;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d q = rs.q();
    const Eigen::Matrix2d expected = ref.mass_matrix(q);
    const Eigen::Matrix2d got = leg.mass_matrix(q.cast<S>()).template cast<double>();
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), tol) << "q=" << q.transpose();
    // And the energy itself for a random velocity.
    const Eigen::Vector2d dq = rs.dq();
    EXPECT_NEAR(double(leg.kinetic_energy(q.cast<S>(), dq.cast<S>())), ref.kinetic_energy(q, dq),
                tol * (1 + dq.squaredNorm()));
  }
}

TYPED_TEST(LegTyped, ForwardKinematicsFollowsConvention) {
  using S = TypeParam;
  const auto params = rlc::LegParameters<S>::default_scenario();
  const rlc::LegModel<S> leg(params);
  const double l1 = params.thigh.length_m, l2 = params.shank.length_m;
  const double tol = kIsFloat<S> ? 1e-6 : 1e-14;
  // Standing: straight down.
  EXPECT_LT((to_d(leg.knee_position(v2<S>(0, 0))) - Eigen::Vector2d(0, -l1)).norm(), tol);
  EXPECT_LT((to_d(leg.ankle_position(v2<S>(0, 0))) - Eigen::Vector2d(0, -l1 - l2)).norm(), tol);
  // Hip flexed 90°: thigh horizontal, forward (+x); shank hangs down.
  EXPECT_LT((to_d(leg.knee_position(v2<S>(90 * kDeg, 90 * kDeg))) - Eigen::Vector2d(l1, 0)).norm(),
            tol);
  EXPECT_LT(
      (to_d(leg.ankle_position(v2<S>(90 * kDeg, 90 * kDeg))) - Eigen::Vector2d(l1, -l2)).norm(),
      tol);
  // Knee flexed 90° with the thigh vertical: the shank points backward (−x).
  EXPECT_LT((to_d(leg.ankle_position(v2<S>(0, 90 * kDeg))) - Eigen::Vector2d(-l2, -l1)).norm(),
            tol);
  // Jacobians of attachment points against central differences (in double).
  const rlc::LegModel<double> legd(rlc::LegParameters<double>::default_scenario());
  RandomState rs;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector2d q = rs.q();
    const double s = 0.3 * (k % 3 + 1) * 0.33;
    const double h = 1e-6;
    Eigen::Matrix2d jt, js;
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d dqv = Eigen::Vector2d::Zero();
      dqv[c] = h;
      jt.col(c) = (legd.point_on_thigh(q + dqv, s) - legd.point_on_thigh(q - dqv, s)) / (2 * h);
      js.col(c) = (legd.point_on_shank(q + dqv, s) - legd.point_on_shank(q - dqv, s)) / (2 * h);
    }
    const double jtol = kIsFloat<S> ? 1e-5 : 1e-8;
    EXPECT_LT((leg.point_on_thigh_jacobian(q.cast<S>(), S(s)).template cast<double>() - jt)
                  .cwiseAbs()
                  .maxCoeff(),
              jtol);
    EXPECT_LT((leg.point_on_shank_jacobian(q.cast<S>(), S(s)).template cast<double>() - js)
                  .cwiseAbs()
                  .maxCoeff(),
              jtol);
  }
  // A positive knee torque from rest drives q_knee positive.
  EXPECT_GT(leg.forward_dynamics(v2<S>(0, 0), v2<S>(0, 0), v2<S>(0, 1))[1], S(0));
  EXPECT_GT(leg.forward_dynamics(v2<S>(0, 0), v2<S>(0, 0), v2<S>(1, 0))[0], S(0));
}

TYPED_TEST(LegTyped, MdotMinusTwoCIsSkewAndCqdotMatchesLagrangian) {
  using S = TypeParam;
  const auto params = rlc::LegParameters<S>::default_scenario();
  const rlc::LegModel<S> leg(params);
  const ReferenceLeg ref = ReferenceLeg::from(params);
  const double tol = kIsFloat<S> ? 5e-5 : 1e-6;
  RandomState rs;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d q = rs.q(), dq = rs.dq();
    // Ṁ by central differences of the model's M along q̇ (in double).
    const double h = 1e-5;
    const rlc::LegModel<double> legd(rlc::LegParameters<double>::default_scenario());
    const Eigen::Matrix2d mdot =
        (legd.mass_matrix(q + h * dq) - legd.mass_matrix(q - h * dq)) / (2 * h);
    const Eigen::Matrix2d c =
        leg.coriolis_matrix(q.cast<S>(), dq.cast<S>()).template cast<double>();
    const Eigen::Matrix2d n = mdot - 2 * c;
    EXPECT_LT((n + n.transpose()).cwiseAbs().maxCoeff(), tol) << "q=" << q.transpose();
    // Lagrange: C q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q, with M from the segment energies.
    const double hq = 1e-4;
    const Eigen::Matrix2d mdot_ref =
        (ref.mass_matrix(q + hq * dq) - ref.mass_matrix(q - hq * dq)) / (2 * hq);
    Eigen::Vector2d grad_ke;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[i] = hq;
      grad_ke[i] =
          (dq.dot(ref.mass_matrix(q + e) * dq) - dq.dot(ref.mass_matrix(q - e) * dq)) / (4 * hq);
    }
    const Eigen::Vector2d cqd_ref = mdot_ref * dq - grad_ke;
    EXPECT_LT((c * dq - cqd_ref).cwiseAbs().maxCoeff(),
              (kIsFloat<S> ? 1e-5 : 1e-6) * (1 + dq.squaredNorm()))
        << "q=" << q.transpose() << " dq=" << dq.transpose();
  }
}

TYPED_TEST(LegTyped, GravityAndElasticAreGradientsOfPotentials) {
  using S = TypeParam;
  auto params = rlc::LegParameters<S>::default_scenario();
  params.neutral_angle_rad = v2<S>(0.1, 0.3);
  params.end_of_range.enabled = true;
  const rlc::LegModel<S> leg(params);
  const ReferenceLeg ref = ReferenceLeg::from(params);
  const rlc::LegModel<double> legd([&] {
    rlc::LegParameters<double> p;
    p.thigh = {ref.m1, ref.L1, ref.c1, ref.I1};
    p.shank = {ref.m2, ref.L2, ref.c2, ref.I2};
    p.stiffness_nm_rad = params.stiffness_nm_rad.template cast<double>();
    p.neutral_angle_rad = params.neutral_angle_rad.template cast<double>();
    p.end_of_range.enabled = true;
    return p;
  }());
  const double tol = kIsFloat<S> ? 5e-5 : 1e-6;
  RandomState rs;
  const double h = 1e-6;
  for (int k = 0; k < 200; ++k) {
    // Include angles beyond the end-of-range limits and beyond the exponent cap.
    Eigen::Vector2d q = rs.q();
    if (k % 10 == 0) q = Eigen::Vector2d(-5.0, 4.0);
    Eigen::Vector2d g_ref, e_ref;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[i] = h;
      g_ref[i] = (ref.gravitational_energy(q + e) - ref.gravitational_energy(q - e)) / (2 * h);
      e_ref[i] = (legd.elastic_energy(q + e) - legd.elastic_energy(q - e)) / (2 * h);
    }
    EXPECT_LT((to_d(leg.gravity(q.cast<S>())) - g_ref).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(double(leg.gravitational_energy(q.cast<S>())), ref.gravitational_energy(q), tol);
    const Eigen::Vector2d e_got = to_d(leg.elastic(q.cast<S>()));
    EXPECT_LT((e_got - e_ref).cwiseAbs().maxCoeff(), tol * (1 + e_ref.cwiseAbs().maxCoeff()))
        << "q=" << q.transpose();
  }
  // Hand-written elastic torque at one pose: linear part and the documented
  // Riener–Edrich form E = k(q − q0) − k1 e^(−k2(q−q_low)) + k3 e^(−k4(q_high−q)).
  const auto& r = params.end_of_range;
  const Eigen::Vector2d q(0.5, 1.2);
  for (int i = 0; i < 2; ++i) {
    const double expected =
        double(params.stiffness_nm_rad[i]) * (q[i] - double(params.neutral_angle_rad[i])) -
        double(r.lower_gain_nm[i]) *
            std::exp(-double(r.lower_rate_per_rad[i]) * (q[i] - double(r.lower_angle_rad[i]))) +
        double(r.upper_gain_nm[i]) *
            std::exp(-double(r.upper_rate_per_rad[i]) * (double(r.upper_angle_rad[i]) - q[i]));
    EXPECT_NEAR(double(leg.elastic(q.cast<S>())[i]), expected, kIsFloat<S> ? 1e-5 : 1e-12);
  }
  // Near the lower limit the passive moment pushes back into the range.
  EXPECT_LT(leg.elastic(v2<S>(-35 * kDeg, 0))[0], S(-1));
  // Switched off: E and its energy vanish.
  rlc::LegModel<S> off(params);
  off.set_elastic_enabled(false);
  off.set_viscous_enabled(false);
  EXPECT_EQ(off.elastic(v2<S>(1, 1)), V2<S>::Zero());
  EXPECT_EQ(off.elastic_energy(v2<S>(1, 1)), S(0));
  EXPECT_EQ(off.viscous(v2<S>(1, -1)), V2<S>::Zero());
  EXPECT_FALSE(off.elastic_enabled());
  EXPECT_FALSE(off.viscous_enabled());
  EXPECT_NEAR(double(leg.viscous(v2<S>(2, -4))[0]), 2.0 * params.damping_nms_rad[0], 1e-6);
  EXPECT_NEAR(double(leg.viscous(v2<S>(2, -4))[1]), -4.0 * params.damping_nms_rad[1], 1e-6);
}

TYPED_TEST(LegTyped, InverseDynamicsOfForwardDynamicsReturnsTorque) {
  using S = TypeParam;
  auto params = rlc::LegParameters<S>::default_scenario();
  params.end_of_range.enabled = true;
  const rlc::LegModel<S> leg(params);
  const double tol = kIsFloat<S> ? 2e-4 : 1e-9;
  RandomState rs;
  for (int k = 0; k < 1000; ++k) {
    const auto q = rs.q().cast<S>().eval();
    const auto dq = rs.dq().cast<S>().eval();
    const auto tau = rs.tau().cast<S>().eval();
    const V2<S> ddq = leg.forward_dynamics(q, dq, tau);
    const V2<S> back = leg.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((back - tau).template cast<double>().cwiseAbs().maxCoeff(),
              tol * (1 + double(tau.cwiseAbs().maxCoeff())));
    // And forward dynamics agrees with a general-purpose solve of M q̈ = τ − bias.
    const Eigen::Matrix2d m = leg.mass_matrix(q).template cast<double>();
    const Eigen::Vector2d rhs = (tau - leg.bias(q, dq)).template cast<double>();
    const Eigen::Vector2d ddq_ref = m.ldlt().solve(rhs);
    EXPECT_LT((to_d(ddq) - ddq_ref).cwiseAbs().maxCoeff(),
              (kIsFloat<S> ? 1e-4 : 1e-10) * (1 + ddq_ref.cwiseAbs().maxCoeff()));
  }
}

// Integrates 10 s at 1 kHz with zero torque and returns max |ΔE| relative to
// the energy above the hanging rest pose.
template <typename S>
double relative_energy_drift(const rlc::LegModel<S>& leg, const Eigen::Vector4d& x0_d) {
  using State = typename rlc::LegModel<S>::State;
  State x = x0_d.cast<S>();
  const V2<S> zero = V2<S>::Zero();
  const auto f = [&](S, const State& s) { return leg.state_derivative(s, zero); };
  const auto energy = [&](const State& s) {
    return double(leg.total_energy(s.template head<2>(), s.template tail<2>()));
  };
  const double e0 = energy(x);
  const double e_rest = double(leg.potential_energy(V2<S>::Zero()));
  const double scale = e0 - e_rest;
  double worst = 0;
  const S dt = S(1e-3);
  for (int k = 0; k < 10000; ++k) {
    x = rlc::rk4_step(f, x, S(k) * dt, dt);
    worst = std::max(worst, std::abs(energy(x) - e0));
  }
  return worst / scale;
}

TYPED_TEST(LegTyped, Rk4ConservesEnergyWithoutDissipation) {
  using S = TypeParam;
  const double tol = kIsFloat<S> ? 2e-3 : 1e-6;
  const Eigen::Vector4d x0(60 * kDeg, 30 * kDeg, 1.0, -2.0);
  rlc::LegModel<S> leg(rlc::LegParameters<S>::default_scenario());
  leg.set_viscous_enabled(false);
  leg.set_elastic_enabled(false);
  const double drift_conservative = relative_energy_drift(leg, x0);
  EXPECT_LT(drift_conservative, tol);
  // With the elastic term on (still no damping), gravity + elastic potential.
  leg.set_elastic_enabled(true);
  EXPECT_LT(relative_energy_drift(leg, x0), tol);
  auto params = rlc::LegParameters<S>::default_scenario();
  params.end_of_range.enabled = true;
  rlc::LegModel<S> stiff(params);
  stiff.set_viscous_enabled(false);
  EXPECT_LT(relative_energy_drift(stiff, Eigen::Vector4d(20 * kDeg, 30 * kDeg, 1.0, -1.0)), tol);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", drift_conservative);
  this->RecordProperty("relative_drift_conservative", buf);
}

TYPED_TEST(LegTyped, PowerBalanceWithDampingAndTorque) {
  // dE/dt = q̇ᵀ(τ − V): check by integrating the power along an RK4 trajectory.
  using S = TypeParam;
  using State = typename rlc::LegModel<S>::State;
  const rlc::LegModel<S> leg(rlc::LegParameters<S>::default_scenario());
  const V2<S> tau = v2<S>(3.0, -1.5);
  State x = Eigen::Vector4d(10 * kDeg, 40 * kDeg, 0.5, 1.0).cast<S>();
  const auto f = [&](S, const State& s) { return leg.state_derivative(s, tau); };
  const auto power = [&](const State& s) {
    const V2<S> dq = s.template tail<2>();
    return double(dq.dot(tau - leg.viscous(dq)));
  };
  const auto energy = [&](const State& s) {
    return double(leg.total_energy(s.template head<2>(), s.template tail<2>()));
  };
  const double e0 = energy(x);
  double work = 0;
  const S dt = S(1e-3);
  double p_prev = power(x);
  for (int k = 0; k < 5000; ++k) {
    x = rlc::rk4_step(f, x, S(k) * dt, dt);
    const double p = power(x);
    work += 0.5 * (p + p_prev) * double(dt);  // trapezoid
    p_prev = p;
  }
  const double de = energy(x) - e0;
  EXPECT_NEAR(de, work, kIsFloat<S> ? 5e-3 : 1e-5) << "ΔE=" << de << " work=" << work;
  // The damping really dissipates: without τ the energy only decreases.
  State y = Eigen::Vector4d(60 * kDeg, 30 * kDeg, 1.0, -2.0).cast<S>();
  const auto g = [&](S, const State& s) { return leg.state_derivative(s, V2<S>::Zero()); };
  double e_prev = energy(y);
  for (int k = 0; k < 2000; ++k) {
    y = rlc::rk4_step(g, y, S(k) * dt, dt);
    const double e = energy(y);
    EXPECT_LE(e, e_prev + (kIsFloat<S> ? 1e-5 : 1e-12));
    e_prev = e;
  }
}

TYPED_TEST(LegTyped, AnthropometryMatchesReferenceTable) {
  using S = TypeParam;
  const auto p = rlc::LegParameters<S>::from_anthropometry(S(1.75), S(70));
  // docs/anthropometry.md, 70 kg / 1.75 m, quoted to the printed digits
  // (half a unit of the last digit, plus a hair for 0.4305 → "0.431").
  const double rd = 0.5001e-3;
  EXPECT_NEAR(p.thigh.mass_kg, 7.0, 0.05);
  EXPECT_NEAR(p.thigh.length_m, 0.429, rd);
  EXPECT_NEAR(p.thigh.com_m, 0.186, rd);
  EXPECT_NEAR(p.thigh.inertia_com_kgm2, 0.134, rd);
  EXPECT_NEAR(p.shank.mass_kg, 4.27, 10 * rd);
  EXPECT_NEAR(p.shank.length_m, 0.431, rd);
  EXPECT_NEAR(p.shank.com_m, 0.261, rd);
  EXPECT_NEAR(p.shank.inertia_com_kgm2, 0.137, rd);
  // And Winter's fractions exactly: L = f H, m = f M, COM = f L, I = m (ρL)².
  const double t = std::is_same_v<S, float> ? 1e-6 : 1e-14;
  EXPECT_NEAR(p.thigh.length_m, 0.245 * 1.75, t);
  EXPECT_NEAR(p.shank.mass_kg, 0.061 * 70, 10 * t);
  EXPECT_NEAR(p.shank.com_m, 0.606 * 0.246 * 1.75, t);
  EXPECT_NEAR(p.shank.inertia_com_kgm2, 0.061 * 70 * std::pow(0.416 * 0.246 * 1.75, 2), t);
  // Default passive terms (docs/design.md §5).
  EXPECT_EQ(p.stiffness_nm_rad, v2<S>(5, 3));
  EXPECT_EQ(p.neutral_angle_rad, v2<S>(0, 0));
  EXPECT_EQ(p.damping_nms_rad, v2<S>(1.0, 0.5));
  EXPECT_NEAR(p.gravity_m_s2, 9.81, 1e-6);
  EXPECT_FALSE(p.end_of_range.enabled);
  // Scaling: mass fractions scale with M, lengths with H, inertia with M·H².
  const auto q = rlc::LegParameters<S>::from_anthropometry(S(1.6), S(35));
  EXPECT_NEAR(q.thigh.mass_kg, 3.5, 1e-5);
  EXPECT_NEAR(q.shank.length_m, 0.246 * 1.6, 1e-6);
  EXPECT_NEAR(q.thigh.inertia_com_kgm2, 3.5 * std::pow(0.323 * 0.245 * 1.6, 2), 1e-6);
  // Every field stays overridable.
  auto r = p;
  r.shank.mass_kg = S(5);
  r.damping_nms_rad = v2<S>(0, 0);
  const rlc::LegModel<S> leg(r);
  EXPECT_EQ(leg.parameters().shank.mass_kg, S(5));
  EXPECT_EQ(rlc::LegParameters<S>::default_scenario().thigh.mass_kg, p.thigh.mass_kg);
}

template <typename F>
std::string config_error_of(F&& f) {
  try {
    f();
  } catch (const rlc::ConfigError& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

TYPED_TEST(LegTyped, BadParametersThrowConfigErrorNamingTheField) {
  using S = TypeParam;
  using P = rlc::LegParameters<S>;
  const auto base = P::default_scenario();
  const auto build = [](const P& p) { return [p] { rlc::LegModel<S> leg(p); }; };
  const S nan = std::numeric_limits<S>::quiet_NaN();
  struct Case {
    std::string field;
    P p;
  };
  std::vector<Case> cases;
  auto add = [&](std::string f, auto mutate) {
    P p = base;
    mutate(p);
    cases.push_back({std::move(f), p});
  };
  add("thigh.mass_kg", [](P& p) { p.thigh.mass_kg = 0; });
  add("shank.mass_kg", [](P& p) { p.shank.mass_kg = -1; });
  add("thigh.length_m", [](P& p) { p.thigh.length_m = 0; });
  add("shank.length_m", [&](P& p) { p.shank.length_m = nan; });
  add("thigh.com_m", [](P& p) { p.thigh.com_m = p.thigh.length_m * S(1.01); });
  add("shank.com_m", [](P& p) { p.shank.com_m = S(-0.01); });
  add("thigh.inertia_com_kgm2", [](P& p) { p.thigh.inertia_com_kgm2 = S(-0.1); });
  add("shank.inertia_com_kgm2",
      [](P& p) { p.shank.inertia_com_kgm2 = std::numeric_limits<S>::infinity(); });
  add("gravity_m_s2", [](P& p) { p.gravity_m_s2 = 0; });
  add("stiffness_nm_rad[1]", [](P& p) { p.stiffness_nm_rad[1] = -3; });
  add("neutral_angle_rad[0]", [&](P& p) { p.neutral_angle_rad[0] = nan; });
  add("damping_nms_rad[0]", [](P& p) { p.damping_nms_rad[0] = -1; });
  add("end_of_range.lower_rate_per_rad[1]", [](P& p) {
    p.end_of_range.enabled = true;
    p.end_of_range.lower_rate_per_rad[1] = 0;
  });
  add("end_of_range.upper_gain_nm[0]", [](P& p) {
    p.end_of_range.enabled = true;
    p.end_of_range.upper_gain_nm[0] = -1;
  });
  add("end_of_range.upper_angle_rad[1]", [](P& p) {
    p.end_of_range.enabled = true;
    p.end_of_range.upper_angle_rad[1] = p.end_of_range.lower_angle_rad[1];
  });
  add("thigh.inertia_com_kgm2", [](P& p) {  // singular M: point masses, thigh COM on the hip
    p.thigh.inertia_com_kgm2 = 0;
    p.thigh.com_m = 0;
    p.shank.inertia_com_kgm2 = 0;
  });
  for (const auto& c : cases) {
    const std::string what = config_error_of(build(c.p));
    EXPECT_NE(what.find(c.field), std::string::npos) << c.field << " -> " << what;
    EXPECT_EQ(what.rfind("rlc: ", 0), 0u) << what;
  }
  // Disabled end-of-range terms are not checked.
  auto off = base;
  off.end_of_range.lower_rate_per_rad[0] = -1;
  EXPECT_NO_THROW(rlc::LegModel<S>{off});
  // Factory ranges.
  EXPECT_NE(config_error_of([] { P::from_anthropometry(S(0.9), S(70)); }).find("height_m"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { P::from_anthropometry(S(2.6), S(70)); }).find("height_m"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { P::from_anthropometry(S(1.7), S(19)); }).find("mass_kg"),
            std::string::npos);
  EXPECT_NE(config_error_of([&] { P::from_anthropometry(S(1.7), nan); }).find("mass_kg"),
            std::string::npos);
  EXPECT_NO_THROW(P::from_anthropometry(S(1.0), S(200)));
}

TYPED_TEST(LegTyped, RealTimeCallsDoNotAllocate) {
  using S = TypeParam;
  using State = typename rlc::LegModel<S>::State;
  auto params = rlc::LegParameters<S>::default_scenario();
  params.end_of_range.enabled = true;
  const rlc::LegModel<S> leg(params);
  const rlc::PeriodicStepDisturbance<S> step;
  const rlc::SmoothPeriodicDisturbance<S, 4> smooth;
  const rlc::NoDisturbance<S> none;
  rlc::MeasurementNoise<S> noise({v2<S>(1e-3, 1e-3), v2<S>(1e-2, 1e-2), 7});
  State x = Eigen::Vector4d(0.3, 0.6, 0.1, -0.2).cast<S>();
  V2<S> qm, dqm;
  double sink = 0;
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const S phase = S(k) / S(1000);
    const V2<S> d = step(phase) + smooth(phase) + none(phase);
    const V2<S> tau = v2<S>(1.0, -0.5) - d;
    const auto f = [&](S, const State& s) { return leg.state_derivative(s, tau); };
    x = rlc::rk4_step(f, x, S(k) * S(1e-3), S(1e-3));
    const V2<S> q = x.template head<2>(), dq = x.template tail<2>();
    sink += double(leg.forward_dynamics(q, dq, tau).sum());
    sink += double(leg.inverse_dynamics(q, dq, tau).sum());
    sink += double(leg.total_energy(q, dq)) + double(leg.ankle_position(q).sum());
    noise.apply(q, dq, qm, dqm);
    sink += double(qm.sum() + dqm.sum());
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
