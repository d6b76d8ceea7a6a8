// The two modifications beyond the paper that keep long noisy sessions
// bounded: the Q-filter on k̂ (smoothing_per_cycle, periodic_disturbance_learner.hpp)
// and the dead zone on ‖e_s‖ in eq. (12) (dead_zone_rad_s, impedance_bound_law.hpp).
// Oracles: a literal node-by-node sweep written here, and the closed form of
// the impedance step.
#include <gtest/gtest.h>

#include <rlc/control/gains.hpp>
#include <rlc/learning/learning.hpp>

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace {

using rlc::test::expect_config_error;
using Learner = rlc::PeriodicDisturbanceLearner<double, 2, rlc::PeriodicHatBasis<double>>;
using Coefficients = Eigen::Matrix<double, 2, Eigen::Dynamic>;

Coefficients random_coefficients(int n, double bound, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-bound, bound);
  Coefficients k(2, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2; ++i) k(i, j) = u(rng);
  return k;
}

// Θ = 0 (no learning), so only the Q-filter acts. Runs `steps` control
// periods from `start_phase`, the phase advancing `span_nodes` node spacings
// per period.
Learner smoothing_only(int n, double beta, const Coefficients& k0, double start_phase,
                       double span_nodes, int steps, const Learner::JointMask& mask) {
  rlc::DisturbanceLearnerConfig<double, 2> cfg;
  cfg.gain = 0;
  cfg.smoothing_per_cycle = beta;
  Learner l(rlc::PeriodicHatBasis<double>(n), cfg);
  EXPECT_EQ(l.import_coefficients(k0), rlc::LearnerStatus::kOk);
  const double dt = 1e-3, rate = span_nodes / (n * dt);
  for (int s = 0; s < steps; ++s) {
    const double phase = start_phase + s * span_nodes / n;
    EXPECT_EQ(l.update(phase, rate, Eigen::Vector2d(0.3, -0.2), dt, mask), rlc::LearnerStatus::kOk);
  }
  return l;
}

// One gait cycle crosses every node exactly once, in order, whatever the step
// length: the result equals a literal Gauss–Seidel sweep
//   k_j ← k_j + β((k_{j−1} + k_{j+1})/2 − k_j)
// over the nodes j0+1, j0+2, …, j0+N (mod N) after the start phase.
TEST(QFilter, OneCycleIsOneSweepOverTheNodesInPhaseOrder) {
  const int n = 40;
  const double beta = 0.3;
  for (const double span : {0.37, 1.0 / 3.0, 1.6, 2.5}) {  // node spacings per period
    const double start = 0.1234;                           // between nodes 4 and 5
    const int steps = static_cast<int>(std::round(n / span));
    const Coefficients k0 = random_coefficients(n, 10, 7);
    Learner::JointMask all{true, true};
    const Learner l = smoothing_only(n, beta, k0, start, span, steps, all);
    // The nodes the run crosses: those in (start·N, start·N + steps·span].
    const int first = static_cast<int>(std::floor(start * n)) + 1;
    const int last = static_cast<int>(std::floor(start * n + steps * span));
    Coefficients k = k0;
    for (int node = first; node <= last; ++node) {
      const int j = node % n;
      const int before = (j + n - 1) % n, after = (j + 1) % n;
      for (int i = 0; i < 2; ++i) k(i, j) += beta * (0.5 * (k(i, before) + k(i, after)) - k(i, j));
    }
    EXPECT_GE(last - first + 1, n - 3) << span;  // about one cycle of nodes
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < 2; ++i)
        EXPECT_NEAR(l.coefficients()(i, j), k(i, j), 1e-12) << "span " << span << " j " << j;
  }
}

TEST(QFilter, LeavesAConstantProfileUnchangedAndShrinksTheAlternatingMode) {
  const int n = 20;
  Learner::JointMask all{true, true};
  Coefficients flat(2, n);
  flat.row(0).setConstant(7.5);
  flat.row(1).setConstant(-3.0);
  const Learner a = smoothing_only(n, 0.5, flat, 0.02, 0.4, 10 * 50, all);
  EXPECT_EQ(a.coefficients(), flat);  // (c + c)/2 − c = 0 exactly

  Coefficients zigzag(2, n);
  for (int j = 0; j < n; ++j) zigzag.col(j).setConstant(j % 2 ? -1.0 : 1.0);
  const double beta = 0.05;
  const Learner b = smoothing_only(n, beta, zigzag, 0.02, 0.4, 10 * 50, all);  // 10 cycles
  // Each pass moves every value at least β of the way towards a neighbour mean
  // of the opposite sign: |k| ≤ (1 − β)^cycles.
  EXPECT_LE(b.coefficients().cwiseAbs().maxCoeff(), std::pow(1 - beta, 10));
  EXPECT_GT(b.coefficients().cwiseAbs().maxCoeff(), std::pow(1 - 2 * beta, 10) * 0.5);
}

TEST(QFilter, KeepsTheBoxRespectsTheMaskAndTheFreeze) {
  const int n = 30;
  const Coefficients k0 = random_coefficients(n, 4, 3);
  Learner::JointMask hip_only{true, false};
  const Learner l = smoothing_only(n, 0.8, k0, 0.5, 0.7, 300, hip_only);
  // Convex combinations of values in [−4, 4] stay in it.
  EXPECT_LE(l.coefficients().row(0).cwiseAbs().maxCoeff(), k0.row(0).cwiseAbs().maxCoeff());
  EXPECT_NE(Eigen::RowVectorXd(l.coefficients().row(0)), Eigen::RowVectorXd(k0.row(0)));
  EXPECT_EQ(Eigen::RowVectorXd(l.coefficients().row(1)), Eigen::RowVectorXd(k0.row(1)));

  rlc::DisturbanceLearnerConfig<double, 2> cfg;
  cfg.smoothing_per_cycle = 0.5;
  Learner frozen(rlc::PeriodicHatBasis<double>(n), cfg);
  ASSERT_EQ(frozen.import_coefficients(k0), rlc::LearnerStatus::kOk);
  frozen.freeze();
  for (int s = 0; s < 3000; ++s)
    EXPECT_EQ(frozen.update(s / 3000.0, 1 / 3.0, Eigen::Vector2d(1, 1), 1e-3),
              rlc::LearnerStatus::kFrozen);
  EXPECT_EQ(frozen.coefficients(), k0);
}

TEST(QFilter, WithLearningStaysWithinTheBoundAndAllocatesNothing) {
  rlc::DisturbanceLearnerConfig<double, 2> cfg;
  cfg.gain = 500;
  cfg.k_max_nm << 2, 1;
  cfg.smoothing_per_cycle = 0.25;
  Learner l(rlc::PeriodicHatBasis<double>(50), cfg);
  std::mt19937 rng(5);
  std::normal_distribution<double> e(0, 2);
  const double dt = 1e-3, rate = 1 / 3.0;
  rlc::test::AllocationCounter count;
  int not_ok = 0;
  for (int s = 0; s < 30000; ++s)
    not_ok += l.update(s * dt * rate, rate, Eigen::Vector2d(e(rng), e(rng)), dt) !=
              rlc::LearnerStatus::kOk;
  EXPECT_EQ(count.count(), 0u);
  EXPECT_EQ(not_ok, 0);
  EXPECT_LE(l.coefficients().row(0).cwiseAbs().maxCoeff(), 2.0);
  EXPECT_LE(l.coefficients().row(1).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_TRUE(l.coefficients().allFinite());
}

TEST(NoiseRobustnessConfig, ErrorsNameFieldAndValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : {-0.1, 1.5, nan})
    expect_config_error(
        [bad] {
          rlc::DisturbanceLearnerConfig<double, 2> c;
          c.smoothing_per_cycle = bad;
          Learner l(rlc::PeriodicHatBasis<double>(20), c);
        },
        "learner.smoothing_per_cycle", bad == bad ? (bad < 0 ? "-0.1" : "1.5") : "nan");
  for (const double bad : {-0.5, nan})
    expect_config_error(
        [bad] {
          rlc::ImpedanceBoundConfig<double> c;
          c.dead_zone_rad_s = bad;
          rlc::ImpedanceBoundLaw<double> law(c);
        },
        "impedance.dead_zone_rad_s", bad == bad ? "-0.5" : "nan");
  expect_config_error(
      [] {
        rlc::RlcGains<double, 2> g;
        g.smoothing_per_cycle = 2;
        g.validate();
      },
      "rlc.smoothing_per_cycle", "2");
  expect_config_error(
      [] {
        rlc::RlcGains<double, 2> g;
        g.dead_zone_rad_s = -1;
        g.validate();
      },
      "rlc.dead_zone_rad_s", "-1");
}

// Constant h: one step from L0 is L0 e^{−x} + ψ dt (‖e_s‖ − δ)⁺ Φ (1 − e^{−x})/x,
// x = ψ h dt (the closed form of dL/dt = ψ(aΦ − hL) over dt).
TEST(ImpedanceDeadZone, DrivesWithTheExcessOverTheDeadZoneOnly) {
  const double psi = 0.5, h = 0.8, dt = 1e-2, delta = 0.1;
  rlc::ImpedanceBoundConfig<double> cfg;
  cfg.psi = psi;
  cfg.dead_zone_rad_s = delta;
  cfg.l_initial << 0.4, 0.3, 0.2, 0.1;
  const Eigen::Vector4d phi(1, 2.5, 4, 0.5);
  const double x = psi * h * dt;
  for (const double es : {0.0, 0.05, 0.1, 0.1000001, 0.35, 2.0}) {
    rlc::ImpedanceBoundLaw<double, rlc::ConstantSchedule<double>> law(
        cfg, rlc::ConstantSchedule<double>{h});
    ASSERT_EQ(law.update(es, phi, 0.0, dt), rlc::LearnerStatus::kOk);
    const double excess = std::max(0.0, es - delta);
    for (int c = 0; c < 4; ++c) {
      const double exact =
          cfg.l_initial[c] * std::exp(-x) - psi * dt * excess * phi[c] * std::expm1(-x) / x;
      EXPECT_NEAR(law.estimate()[c], exact, 1e-14) << "|e_s| = " << es << ", component " << c;
    }
  }
}

// With ‖e_s‖ inside the dead zone and h → 0 (the paper's schedule late in a
// session) L̂ no longer moves; without the dead zone the same signal pumps it up.
TEST(ImpedanceDeadZone, NoiseInsideTheDeadZoneDoesNotPumpLHat) {
  rlc::ImpedanceBoundConfig<double> with, without;
  with.psi = without.psi = 1e-3;
  with.dead_zone_rad_s = 0.1;
  rlc::ImpedanceBoundLaw<double> a(with), b(without);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> noise(0, 0.1);
  const Eigen::Vector4d phi(1, 3, 9, 20);
  const double dt = 1e-3;
  for (int k = 0; k < 600000; ++k) {  // 10 minutes, t from 1000 s
    const double t = 1000 + k * dt, es = noise(rng);
    ASSERT_EQ(a.update(es, phi, t, dt), rlc::LearnerStatus::kOk);
    ASSERT_EQ(b.update(es, phi, t, dt), rlc::LearnerStatus::kOk);
  }
  EXPECT_EQ(a.estimate(), Eigen::Vector4d::Zero());
  // E‖e_s‖ = 0.05: about ψ·0.05·Φ per second over 600 s.
  EXPECT_NEAR(b.estimate()[0], 1e-3 * 0.05 * 600, 0.05 * 1e-3 * 0.05 * 600);
}

}  // namespace
