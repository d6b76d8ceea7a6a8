// Feasibility along a trajectory and the torque-polygon margin.
#include "oracle.hpp"
#include "problems.hpp"

#include <rlc/cable/cable.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace {

using rlc::BoundedTensionSolver;
using rlc::FeasibilitySample;

// Hand-written gravity torque of the two-segment leg (Winter, 70 kg, 1.75 m):
// thigh 7.0 kg, COM 0.186 m; shank+foot 4.27 kg, COM 0.261 m below the knee.
// τ = −∂V/∂q with V = m g y; a torque that holds the leg is +∂V/∂q.
Eigen::Vector2d holding_torque(const Eigen::Vector2d& q) {
  const double g = 9.81, lt = 0.429, m1 = 7.0, c1 = 0.186, m2 = 4.27, c2 = 0.261;
  const double phi = q[0] - q[1];
  // y_thigh_com = −c1 cos q_h; y_shank_com = −lt cos q_h − c2 cos φ.
  const double dv_dqh =
      m1 * g * c1 * std::sin(q[0]) + m2 * g * (lt * std::sin(q[0]) + c2 * std::sin(phi));
  const double dv_dqk = -m2 * g * c2 * std::sin(phi);
  return {dv_dqh, dv_dqk};
}

template <typename T>
class FeasibilityTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FeasibilityTyped, Scalars);

// A gait cycle with gravity-holding torques plus a ±20 N·m / ±10 N·m periodic
// disturbance: feasible everywhere, tensions in bounds, margins reported.
TYPED_TEST(FeasibilityTyped, GaitCycleWithGravityIsFeasible) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  const BoundedTensionSolver<S> solver;
  const auto gait = rlc::presets::paper_gait<double>();
  std::vector<FeasibilitySample<S>> samples;
  for (int k = 0; k < 600; ++k) {
    const double phase = k / 600.0;
    const Eigen::Vector2d q = gait.at_phase(phase).position;
    const Eigen::Vector2d tau =
        holding_torque(q) +
        Eigen::Vector2d(20 * std::sin(2 * M_PI * phase), 10 * std::cos(2 * M_PI * phase));
    samples.push_back({q.cast<S>(), tau.cast<S>()});
  }
  const auto rep = rlc::check_feasibility(
      g, solver, std::span<const FeasibilitySample<S>>(samples.data(), samples.size()));
  EXPECT_TRUE(rep.feasible);
  EXPECT_EQ(rep.samples, 600u);
  EXPECT_EQ(rep.infeasible_samples, 0u);
  EXPECT_LE(rep.worst_residual_nm, S(std::is_same_v<S, float> ? 1e-2 : 1e-9));
  EXPECT_GE(rep.min_tension_n, S(10));
  EXPECT_LE(rep.max_tension_n, S(400));
  EXPECT_GE(rep.min_tension_margin_n, S(0));
  EXPECT_GT(rep.min_torque_margin_nm, S(30));
  ASSERT_LT(rep.worst_sample, samples.size());
  // The reported worst sample really has the smallest tension margin.
  S smallest = std::numeric_limits<S>::infinity();
  std::size_t arg = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto res = solver.solve(rlc::structure_matrix(g, samples[k].q_rad), samples[k].tau_nm);
    const S m = std::min((res.tensions_n - solver.limits().min_n).minCoeff(),
                         (solver.limits().max_n - res.tensions_n).minCoeff());
    if (m < smallest) {
      smallest = m;
      arg = k;
    }
  }
  EXPECT_EQ(rep.worst_sample, arg);
  EXPECT_EQ(rep.min_tension_margin_n, smallest);
  // What the paper's pseudo-inverse would have asked for, sample by sample.
  const rlc::PseudoInverseTensionSolver<S> pinv;
  S pmin = std::numeric_limits<S>::infinity(), pmax = -pmin;
  for (const auto& smp : samples) {
    const auto t = pinv.solve(rlc::structure_matrix(g, smp.q_rad), smp.tau_nm).tensions_n;
    pmin = std::min(pmin, t.minCoeff());
    pmax = std::max(pmax, t.maxCoeff());
  }
  EXPECT_EQ(rep.pinv_min_tension_n, pmin);
  EXPECT_EQ(rep.pinv_max_tension_n, pmax);
  EXPECT_LT(rep.pinv_min_tension_n, S(0));  // the paper's solution would push

  // The two-span overload agrees.
  std::vector<V2> qs, taus;
  for (const auto& s : samples) {
    qs.push_back(s.q_rad);
    taus.push_back(s.tau_nm);
  }
  const auto rep2 = rlc::check_feasibility(g, solver, std::span<const V2>(qs.data(), qs.size()),
                                           std::span<const V2>(taus.data(), taus.size()));
  EXPECT_EQ(rep2.feasible, rep.feasible);
  EXPECT_EQ(rep2.worst_sample, rep.worst_sample);
  EXPECT_EQ(rep2.min_torque_margin_nm, rep.min_torque_margin_nm);
}

TEST(Feasibility, FlagsInfeasibleSamples) {
  const auto g = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  const BoundedTensionSolver<double> solver;
  std::vector<FeasibilitySample<double>> samples(20);
  for (int k = 0; k < 20; ++k) samples[k].q_rad = Eigen::Vector2d(0.02 * k - 0.2, 0.03 * k);
  samples[13].tau_nm = Eigen::Vector2d(0, 400);  // far beyond any knee capacity
  samples[5].tau_nm = Eigen::Vector2d(300, 0);   // beyond the hip capacity, less so
  const auto rep = rlc::check_feasibility(
      g, solver, std::span<const FeasibilitySample<double>>(samples.data(), samples.size()));
  EXPECT_FALSE(rep.feasible);
  EXPECT_EQ(rep.infeasible_samples, 2u);
  EXPECT_EQ(rep.worst_sample, 13u);
  EXPECT_EQ(rep.worst_residual_sample, 13u);
  EXPECT_GT(rep.worst_residual_nm, 100.0);
  EXPECT_LT(rep.min_torque_margin_nm, 0.0);
  EXPECT_EQ(rep.min_torque_margin_sample, 13u);
  EXPECT_GE(rep.min_tension_n, 10.0);  // the fallback stays within bounds
  EXPECT_LE(rep.max_tension_n, 400.0);

  const auto empty =
      rlc::check_feasibility(g, solver, std::span<const FeasibilitySample<double>>());
  EXPECT_TRUE(empty.feasible);
  EXPECT_EQ(empty.samples, 0u);
}

// The margin's sign agrees with the oracle's feasibility verdict, and moving τ
// by less than the margin in any direction keeps it feasible.
TEST(Feasibility, TorqueMarginAgreesWithTheOracle) {
  rlc::test::ProblemGenerator gen(99);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI);
  int inside = 0, outside = 0;
  for (int k = 0; k < 300; ++k) {
    const auto p = gen.next();
    rlc::TensionLimits<double> lim;
    lim.min_n = p.min_n;
    lim.max_n = p.max_n;
    const double m = rlc::torque_margin_nm(p.a, lim, p.tau_nm);
    const auto o = rlc::test::enumerate_oracle<double, 6>(p.a, p.tau_nm, p.min_n, p.max_n);
    if (m > 1e-6) {
      ++inside;
      EXPECT_LT(o.residual_nm, 1e-8) << k;
      for (int d = 0; d < 2; ++d) {
        const double t = ang(rng);
        const Eigen::Vector2d moved =
            p.tau_nm + 0.999 * m * Eigen::Vector2d(std::cos(t), std::sin(t));
        const auto om = rlc::test::enumerate_oracle<double, 6>(p.a, moved, p.min_n, p.max_n);
        EXPECT_LT(om.residual_nm, 1e-8);
      }
    } else if (m < -1e-6) {
      ++outside;
      EXPECT_GT(o.residual_nm, 1e-9) << k;
      EXPECT_LE(-m, o.residual_nm + 1e-9);  // |margin| ≤ distance outside
    }
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 50);
}

}  // namespace
