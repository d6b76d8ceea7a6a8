// RigidLegPlant: where the RK4 stages sample D(φ), how the clock advances, and
// that the disturbance scale and the per-stage torque reach the dynamics.
#include <gtest/gtest.h>

#include <rlc/model/model.hpp>
#include <rlc/sim/leg_plant.hpp>

#include <Eigen/Core>

#include <vector>

namespace {

using V2 = Eigen::Vector2d;

/// Records the phases it is evaluated at; D = (c, −c).
struct RecordingDisturbance {
  std::vector<double>* phases;
  double c{1.0};
  V2 operator()(double phase) const {
    phases->push_back(phase);
    return V2(c, -c);
  }
};

rlc::LegModel<double> default_leg() {
  return rlc::LegModel<double>(rlc::LegParameters<double>::default_scenario());
}

TEST(RigidLegPlant, StagesSampleTheDisturbanceAtTheirPhaseAndTheClockAdvances) {
  std::vector<double> phases;
  const double omega = 2.094, h = 1e-3;
  rlc::RigidLegPlant<double, RecordingDisturbance> plant(
      default_leg(), RecordingDisturbance{&phases}, rlc::GaitPhaseClock<double>(omega));
  plant.clock().reset(0.25);
  const double phi0 = plant.clock().phase(), rate = plant.clock().phase_rate_hz();
  ASSERT_EQ(plant.step_held(V2(1.0, 2.0), h), rlc::ClockStatus::kOk);
  ASSERT_EQ(phases.size(), 4u);  // RK4: t, t + h/2 (twice), t + h
  EXPECT_DOUBLE_EQ(phases[0], phi0);
  EXPECT_DOUBLE_EQ(phases[1], phi0 + rate * h / 2);
  EXPECT_DOUBLE_EQ(phases[2], phi0 + rate * h / 2);
  EXPECT_DOUBLE_EQ(phases[3], phi0 + rate * h);
  EXPECT_NEAR(plant.clock().phase(), phi0 + rate * h, 1e-15);
  EXPECT_NEAR(plant.clock().elapsed_s(), h, 1e-18);
}

// With D scaled by s, the plant under torque τ moves exactly as an unscaled
// plant under τ + (1 − s)·D does (D constant here): the scale multiplies D only.
TEST(RigidLegPlant, DisturbanceScaleActsOnDOnly) {
  std::vector<double> p1, p2;
  const double scale = 0.5, c = 3.0;
  rlc::RigidLegPlant<double, RecordingDisturbance> scaled(
      default_leg(), RecordingDisturbance{&p1, c}, rlc::GaitPhaseClock<double>(2.0));
  rlc::RigidLegPlant<double, RecordingDisturbance> shifted(
      default_leg(), RecordingDisturbance{&p2, c}, rlc::GaitPhaseClock<double>(2.0));
  scaled.set_disturbance_scale(scale);
  const V2 q(0.2, 0.3), dq(0.1, -0.4), tau(4.0, -1.0);
  scaled.set_state(q, dq);
  shifted.set_state(q, dq);
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(scaled.step_held(tau, 1e-3), rlc::ClockStatus::kOk);
    ASSERT_EQ(shifted.step_held(tau + (1 - scale) * V2(c, -c), 1e-3), rlc::ClockStatus::kOk);
  }
  EXPECT_LT((scaled.state() - shifted.state()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((scaled.state().head<2>() - q).norm(), 1e-3);  // it did move
}

// A torque given per stage is evaluated at each stage's state: a joint spring
// τ = −k θ matches a hand-written RK4 of the same ODE, and differs from the
// torque held at the step's start.
TEST(RigidLegPlant, PerStageTorqueSeesTheStageState) {
  std::vector<double> phases;
  const auto leg = default_leg();
  rlc::RigidLegPlant<double, RecordingDisturbance> plant(leg, RecordingDisturbance{&phases, 0.0},
                                                         rlc::GaitPhaseClock<double>(2.0));
  const V2 q(0.3, 0.5), dq(0.0, 0.0);
  plant.set_state(q, dq);
  const double k = 40.0, h = 2e-3;
  using State = rlc::LegModel<double>::State;
  ASSERT_EQ(plant.step([&](const State& xs) { return V2(-k * xs.head<2>()); }, h),
            rlc::ClockStatus::kOk);

  // Oracle: classic RK4 written out on ẋ = f(x) with the spring inside f.
  const auto f = [&](const State& x) { return leg.state_derivative(x, V2(-k * x.head<2>())); };
  State x0;
  x0 << q, dq;
  const State k1 = f(x0), k2 = f(x0 + h / 2 * k1), k3 = f(x0 + h / 2 * k2), k4 = f(x0 + h * k3);
  const State expected = x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  EXPECT_LT((plant.state() - expected).cwiseAbs().maxCoeff(), 1e-14);

  // A torque held at the start-of-step state gives a different result.
  rlc::RigidLegPlant<double, RecordingDisturbance> held(leg, RecordingDisturbance{&phases, 0.0},
                                                        rlc::GaitPhaseClock<double>(2.0));
  held.set_state(q, dq);
  ASSERT_EQ(held.step_held(V2(-k * q), h), rlc::ClockStatus::kOk);
  EXPECT_GT((held.state() - plant.state()).cwiseAbs().maxCoeff(), 1e-9);
}

static_assert(rlc::LegPlant<rlc::RigidLegPlant<double, RecordingDisturbance>>);

}  // namespace
